"""Fixtures shared by the executor tests: a local Ray cluster of 2 CPUs, started once per session, and
an executor of each kind."""

from __future__ import annotations

import os

import pytest


@pytest.fixture(scope="session")
def ray_cluster():
    """A Ray cluster on this machine (2 CPUs), connected: ``make_executor("ray")`` uses it. Skipped
    when Ray is not installed, unless ``CMAPLAN_REQUIRE_RAY=1`` (as scripts/run.sh test sets it)."""
    try:
        import ray
    except ImportError:
        if os.environ.get("CMAPLAN_REQUIRE_RAY") == "1":
            pytest.fail("CMAPLAN_REQUIRE_RAY=1 but Ray is not installed: pip install '.[test,ray]'")
        pytest.skip("Ray is not installed (pip install '.[ray]')")
    import dying
    from ray import cloudpickle

    cloudpickle.register_pickle_by_value(dying)  # the workers import cmaplan, not the tests' helpers
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)  # a new cluster
    yield ray
    ray.shutdown()


@pytest.fixture(params=["local", "ray"])
def executor(request):
    """Two worker processes of this machine, or the session's Ray cluster."""
    from cmaplan.executors import make_executor

    if request.param == "ray":
        request.getfixturevalue("ray_cluster")
    with make_executor(request.param, 2) as chosen:
        yield chosen
