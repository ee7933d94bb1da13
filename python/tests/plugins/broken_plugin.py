"""Not a plugin: it raises while it is loaded."""

raise ImportError("this plugin is broken on purpose")
