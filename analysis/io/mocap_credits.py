"""The collections of the public mocap, their licences and credit lines.

:data:`COLLECTIONS` names, per folder of the public mocap root
(:func:`public_mocap_root`), the skeleton table of its files and the licence
and credit line every trial read from it carries in its metadata. The readers
(:func:`~analysis.io.bvh.read_bvh`, :func:`~analysis.io.acclaim.read_asf_amc`)
and :class:`~analysis.io.public_mocap.PublicMocapDataset` use it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .. import paths

__all__ = ["COLLECTIONS", "DATA_SOURCE", "public_mocap_root"]

#: ``Trial.data_source`` of every trial read from a BVH or ASF/AMC file.
DATA_SOURCE = "real public mocap"


def public_mocap_root() -> Path:
    """The folder holding the public mocap collections (``bandai-namco-1/``, ``cmu-asfamc/``, ...).

    Read from :mod:`analysis.paths` when called, so a changed setting is seen.
    """
    return paths.PUBLIC_MOCAP_DIR


#: Licence / credit line and skeleton per folder of :func:`public_mocap_root`.
COLLECTIONS: dict[str, dict[str, str]] = {
    "bandai-namco-1": {
        "skeleton": "bandai-namco",
        "licence": "CC BY-NC 4.0",
        "credit": (
            "Bandai Namco Research Motion Dataset 1 (c) 2022 Bandai Namco Research Inc., CC BY-NC 4.0; "
            "Kobayashi et al. 2023, arXiv:2306.08861"
        ),
    },
    "cmu-asfamc": {
        "skeleton": "cmu-asf",
        "licence": "CMU Graphics Lab Motion Capture Database terms (free for research)",
        "credit": (
            "The data used in this project was obtained from mocap.cs.cmu.edu. "
            "The database was created with funding from NSF EIA-0196217."
        ),
    },
    "cmu-bvh-iclone": {
        "skeleton": "cmu-iclone",
        "licence": "CMU Graphics Lab Motion Capture Database terms (free for research)",
        "credit": (
            "The data used in this project was obtained from mocap.cs.cmu.edu. The database was created with "
            "funding from NSF EIA-0196217. iClone conversion: DragonForgedTheArtist/IClone-CMU-Mocap."
        ),
    },
    "cmu-bvh-imusim": {
        "skeleton": "cmu-bvh",
        "licence": "CMU Graphics Lab Motion Capture Database terms (free for research)",
        "credit": (
            "The data used in this project was obtained from mocap.cs.cmu.edu. The database was created with "
            "funding from NSF EIA-0196217. BVH export: martinling/imusim test data."
        ),
    },
}


def _collection_of(path: Path) -> str | None:
    try:
        rel = Path(path).resolve().relative_to(public_mocap_root().resolve())
    except ValueError:
        return None
    return rel.parts[0] if len(rel.parts) > 1 else None


def _provenance(path: Path) -> dict[str, Any]:
    coll = _collection_of(path)
    info = COLLECTIONS.get(coll or "", {})
    return {
        "collection": coll,
        "licence": info.get("licence", "unknown: check the source's terms"),
        "credit": info.get("credit", "unknown"),
    }
