# dem: being written
