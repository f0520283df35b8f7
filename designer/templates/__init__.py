"""Jinja2 templates of the web pages the tool writes (package data, loaded by name)."""
