# viz_offscreen: filled in by its issue
