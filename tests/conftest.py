"""Shared test fixtures."""

from __future__ import annotations

import pytest

from analysis import paths


@pytest.fixture(scope="session")
def project_root():
    return paths.PROJECT_ROOT


@pytest.fixture(scope="session")
def public_mocap_dir():
    """The real public mocap folder (``data/external/public_mocap``, or ``STUDY_PUBLIC_MOCAP``).

    It ships with the project, so it is never skipped: a missing folder fails the test that asks for it.
    """
    root = paths.PUBLIC_MOCAP_DIR
    if not root.is_dir():
        pytest.fail(
            f"the public mocap folder {root} is missing: it ships with the project in data/external/public_mocap "
            "(or STUDY_PUBLIC_MOCAP names another one)",
            pytrace=False,
        )
    return root
