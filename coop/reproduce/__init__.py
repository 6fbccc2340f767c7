"""The thesis's artefacts, rebuilt from the library and set beside the published values."""
