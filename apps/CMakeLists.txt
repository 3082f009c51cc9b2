# apps: being written
