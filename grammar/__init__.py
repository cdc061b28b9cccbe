"""The grammar of the .gis language, shipped as package data (loaded by gisdsl.parse)."""
