"""Project tools: the demo, the extension builder, sample-scene makers (not shipped in the extension)."""
