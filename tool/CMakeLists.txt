# tool: filled in by its issue
