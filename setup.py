"""Packages and package data (the rest of the metadata is in pyproject.toml).

The repository keeps its data at the top level (aircraft/, controllers/,
scripts/scenarios/); the wheel ships it as jsbcub/_data/{aircraft,controllers,scenarios}
by mapping those folders to sub-packages of jsbcub._data, so nothing moves in the tree.
jsbcub.resources finds either layout. tests/test_install.py checks that the wheel holds
every tracked file of these folders.
"""

from setuptools import find_namespace_packages, find_packages, setup

DATA = {"aircraft": "aircraft", "controllers": "controllers", "scenarios": "scripts/scenarios"}
# every kind of file the data folders hold (the install test fails on a new kind)
PATTERNS = [f"*.{ext}" for ext in ("xml", "toml", "json", "npz", "md", "csv", "png")]

# each data folder and each of its sub-folders is a (data-only) package: setuptools then
# ships their files without warnings about undeclared packages
data_packages = [f"jsbcub._data.{k}" + (f".{sub}" if sub else "")
                 for k, folder in DATA.items()
                 for sub in ["", *find_namespace_packages(folder, exclude=["*__pycache__*"])]]

setup(
    packages=find_packages("src") + data_packages,
    package_dir={"": "src", **{f"jsbcub._data.{k}": v for k, v in DATA.items()}},
    package_data={p: PATTERNS for p in data_packages},
)
