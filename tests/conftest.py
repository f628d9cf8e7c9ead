"""Suite-wide settings: hypothesis keeps no example database in the working directory."""

from hypothesis import settings

settings.register_profile("suite", database=None)
settings.load_profile("suite")
