"""epc_ros: ament_python package (colcon) that also installs with pip."""

import os
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "epc_ros"

NODES = {
    "plant": "epc_ros.nodes.plant:main",
    "controller": "epc_ros.nodes.controller:main",
    "evaluator": "epc_ros.nodes.evaluator:main",
    "replay": "epc_ros.nodes.replay:main",
    "loop": "epc_ros.nodes.loop:main",
}
TOOLS = {
    "epc-sim": "epc_ros.cli.sim:main",
    "epc-eval": "epc_ros.cli.eval:main",
    "epc-make-bags": "epc_ros.cli.make_bags:main",
    "epc-calibrate": "epc_ros.cli.calibrate:main",
    "epc-report": "epc_ros.cli.report:main",
    "epc-closed-loop": "epc_ros.cli.closed_loop:main",
    "epc-bag-recover": "epc_ros.cli.bag_recover:main",
    "epc-sweep": "epc_ros.cli.sweep:main",
    "epc-faults": "epc_ros.cli.faults:main",
}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    package_data={"epc_ros.nodes": ["intra_process.xml"]},  # epc-loop's Fast DDS profile
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch_scripts", [f for f in glob("launch_scripts/*") if os.path.isfile(f)]),
        (f"share/{PACKAGE}/launch_scripts/manoeuvres", glob("launch_scripts/manoeuvres/*")),
    ],
    python_requires=">=3.10",
    install_requires=["numpy>=1.24", "scipy>=1.10", "mcap>=1.1", "mcap-ros2-support>=0.5", "zstandard>=0.21",
                      "rosbags>=0.10", "PyYAML>=6", "matplotlib>=3.7", "numba>=0.60", "tqdm>=4.60",
                      "dask[distributed]>=2024.8"],
    extras_require={"test": ["pytest>=7", "hypothesis>=6.100", "ruff==0.17.5", "mypy==2.4.1",
                             "types-PyYAML==6.0.12.20261206"]},
    zip_safe=True,
    maintainer="epc_ros maintainers",
    maintainer_email="epc-ros@example.com",
    description="Electro-pneumatic clutch actuator emulation (M0/M1/M2) for ROS 2",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [f"epc-{n}={t}" for n, t in NODES.items()]
        + [f"{n}={t}" for n, t in NODES.items()]
        + [f"{n}={t}" for n, t in TOOLS.items()],
        "pytest11": ["epc_ros = epc_ros.pytest_plugin"],  # the epc_graph fixture in users' suites
    },
)
