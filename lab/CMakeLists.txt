# lab: filled in by its issue
