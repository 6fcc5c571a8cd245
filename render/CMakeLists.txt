# Renderer (OSMesa): filled in by the renderer issue.
