"""Package discovery for setuptools (the metadata lives in ``pyproject.toml``).

Every package under ``designer/`` is found by :func:`setuptools.find_packages`, so a new
subpackage ships without editing a list. Two top-level folders of the checkout ship inside the
package as well, found the same way: ``shaders/`` (the GLSL files) as ``designer.shaders`` and
``presets/`` (the bundled presets, JSON specs and their maps) as ``designer.presets``.
"""

from setuptools import find_namespace_packages, find_packages, setup

MAPPED_FOLDERS = {"designer.shaders": "shaders", "designer.presets": "presets"}
"""Packages whose files live in a top-level folder of the checkout, by package name."""

packages = find_packages(include=["designer", "designer.*"])
for package, folder in MAPPED_FOLDERS.items():
    found = find_namespace_packages(where=folder, exclude=["__pycache__", "*.__pycache__"])
    packages += [package, *(f"{package}.{name}" for name in found)]

setup(packages=sorted(packages), package_dir=MAPPED_FOLDERS)
