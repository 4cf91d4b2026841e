# renderer tests: filled by the renderer issue
