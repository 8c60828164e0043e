"""Package layout only; every other setting is in pyproject.toml.

The design's top-level folders (content/, engine/, tracker/, tools/) install as subpackages of
the one package `snhc`, so nothing generic lands at the top of site-packages.
"""

from setuptools import find_packages, setup

PARTS = ("content", "engine", "tracker", "tools")
package_dir = {"snhc": "snhc", **{f"snhc.{part}": part for part in PARTS}}
packages = ["snhc", *find_packages(include=["snhc.*"])]
for part in PARTS:
    packages += [f"snhc.{p}" for p in find_packages(include=[part, f"{part}.*"])]

setup(packages=packages, package_dir=package_dir)
