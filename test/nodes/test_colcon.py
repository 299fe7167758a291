"""The package as a ROS 2 workspace: colcon build, then the executables as ``ros2 run`` finds them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from epc_ros import topics
from epc_ros.io.bag_read import read_bag
from epc_ros.testing import ros_args

ROOT = Path(__file__).resolve().parents[2]
NODES = ("plant", "controller", "evaluator", "replay")
EXECUTABLES = (*NODES, "loop")  # loop: plant, controller and replay composed in one process


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """A colcon workspace with the package symlinked into src/, built; its install prefix."""
    colcon = shutil.which("colcon") or str(Path(sys.executable).with_name("colcon"))
    ws = tmp_path_factory.mktemp("ws")
    (ws / "src").mkdir()
    (ws / "src" / "epc_ros").symlink_to(ROOT)
    res = subprocess.run([colcon, "build", "--base-paths", "src"], cwd=ws, capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stdout + res.stderr
    return ws / "install" / "epc_ros"


def test_colcon_install_has_every_executable_and_the_index_marker(workspace):
    """colcon installs lib/epc_ros/<node>, the ament index marker and package.xml."""
    for name in EXECUTABLES:
        assert os.access(workspace / "lib" / "epc_ros" / name, os.X_OK), name
    assert (workspace / "share" / "ament_index" / "resource_index" / "packages" / "epc_ros").is_file()
    assert (workspace / "share" / "epc_ros" / "package.xml").is_file()


def test_ros2_run_lookup_starts_every_node(workspace, graph, monkeypatch, tmp_path, duty_csv):
    """Each executable found via get_package_prefix comes up, talks, and stops on SIGINT."""
    from ament_index_python.packages import get_package_prefix

    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{workspace}{os.pathsep}{os.environ.get('AMENT_PREFIX_PATH', '')}")
    prefix = Path(get_package_prefix("epc_ros"))
    assert prefix == workspace
    site = next((workspace / "lib").glob("python*/site-packages"))
    env = {**graph.env, "AMENT_PREFIX_PATH": os.environ["AMENT_PREFIX_PATH"],
           "PYTHONPATH": f"{site}{os.pathsep}{graph.env.get('PYTHONPATH', '')}"}
    bag = tmp_path / "bag"
    params = {"plant": {"model": "M1"}, "controller": {}, "evaluator": {"bag": str(bag)},
              "replay": {"file": str(duty_csv), "t_end": 0.3, "wait_for_subscribers": 2}}
    probe = graph.probe(record=[topics.X_PST, topics.DUTY["sl"], topics.DUTY["se"]])
    procs = {name: subprocess.Popen([str(prefix / "lib" / "epc_ros" / name), *ros_args(params[name])], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for name in NODES}
    graph.processes.extend(procs.values())
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 100, timeout=30)  # plant
    assert graph.wait_for(lambda: probe.count(topics.DUTY["se"]) > 50, timeout=10)  # controller answers
    assert procs["replay"].wait(timeout=30) == 0  # plays to its end and exits
    expected = {"epc_plant", "epc_controller", "epc_evaluator"}
    # discovery of node names can lag behind the data traffic on a loaded machine
    assert graph.wait_for(lambda: expected <= set(graph.nodes[0].get_node_names()), timeout=10), \
        graph.nodes[0].get_node_names()
    for name in ("evaluator", "controller", "plant"):
        assert graph.stop(procs[name]) == 0, procs[name].stdout.read()
    recorded = read_bag(bag)
    assert recorded.times[topics.X_PST].size > 100 and recorded.custom_data["model"] == "M1"
    # the node ran from the colcon install, not the editable checkout's entry points
    assert str(prefix / "lib" / "epc_ros") in procs["plant"].args[0]
