"""bambi_fw build: mavgen bindings from mavlink_defs/, the C core through CFFI."""

import importlib.util
from pathlib import Path

from setuptools import find_packages, setup

ROOT = Path(__file__).resolve().parent


def _codegen():
    spec = importlib.util.spec_from_file_location("_codegen", ROOT / "bambi_fw/mavlink/_codegen.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# Generated code is built, never committed: both dialect bindings come from bambi.xml.
_gen = _codegen()
_gen.generate_python()
_gen.generate_c()

setup(
    name="bambi_fw",
    version="0.1.0",
    description="Reactive collision-avoidance firmware module (C, via CFFI), its MAVLink "
    "harness, and the coverage flight around it.",
    python_requires=">=3.10",
    packages=find_packages(include=["bambi_fw", "bambi_fw.*"]),
    package_data={"bambi_fw": ["py.typed", "data/*", "data/**/*"]},
    include_package_data=True,
    setup_requires=["cffi>=1.15"],
    cffi_modules=["bambi_fw/_ffi_build.py:ffi", "bambi_fw/sim/_simcore_build.py:ffi"],
    install_requires=[
        "cffi>=1.15",
        "numpy>=1.24",
        "scipy>=1.10",
        "pymavlink>=2.4.40",
        "lxml",
        "pyproj>=3.5",
        "shapely>=2.0",
        "matplotlib>=3.7",
        "tqdm>=4.60",
        "dask[distributed]>=2024.1",
        # campaign shards: typed, checksummed Parquet files (bambi_fw/campaign/shards.py)
        "pyarrow>=14",
    ],
    extras_require={
        "dev": ["pytest>=7", "pytest-rerunfailures>=12", "hypothesis>=6.80", "ruckig>=0.9",
                "mavsdk==4.1.0", "pyulog>=1.0", "MAVProxy>=1.8", "rasterio>=1.3",
                # the campaign shards read back by pandas in the tests
                "pandas>=2.0",
                # make mutate: tests/mutation/python_pass.py reads mutmut 3's result files
                "mutmut==3.10.0"],
        # real MAVLink clients and the log reader for the SITL (tests, Flight Review)
        "mavlink": ["mavsdk==4.1.0", "pyulog>=1.0"],
        # terrain-following altitudes from a GeoTIFF DEM (bambi-fw plan --dem)
        "terrain": ["rasterio>=1.3"],
    },
    entry_points={"console_scripts": ["bambi-fw=bambi_fw.cli:main"]},
    zip_safe=False,
)
