"""The Chapter 5 binocular world."""
