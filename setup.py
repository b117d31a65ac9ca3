"""Maps the design card's top-level folders into the plansys namespace.

skills/ installs as ``plansys.skills`` and executors/ as ``plansys.executors``, so no bare
``skills`` or ``executors`` package lands in site-packages. Everything else is in
pyproject.toml.
"""

from setuptools import find_packages, setup

MAPPED = {"plansys": "plansys", "plansys.skills": "skills", "plansys.executors": "executors"}

packages: list[str] = []
package_dir: dict[str, str] = {}
for namespace, folder in MAPPED.items():
    package_dir[namespace] = folder
    packages.append(namespace)
    packages += [f"{namespace}.{sub}" for sub in find_packages(folder)]


setup(
    packages=packages,
    package_dir=package_dir,
    package_data={"plansys.skills": ["**/*.yaml", "**/*.pgm"]},
    include_package_data=True,
)
