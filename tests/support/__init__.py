"""Test-only support code: the independent checks the tests hold the package against (not installed)."""
