# The off-screen renderer (owns OSMesa): filled by the renderer issue.
