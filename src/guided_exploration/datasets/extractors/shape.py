"""Shape features: FPFH descriptors (Rusu et al. 2009; 33 values per point: three 11-bin
histograms of the angles between the normals of a point and of its neighbours) of a point
cloud, pooled into one 33-bin histogram: their mean over the points. A flat surface puts
nearly all of each histogram in one bin; a curved one spreads it.

Radii are fractions of the cloud's bounding-box diagonal, so the features do not depend
on the cloud's units. Normals point towards the header's VIEWPOINT (the sensor). Needs
the optional extra ``shape`` (open3d)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from guided_exploration.common import floats
from guided_exploration.common.errors import DataError
from guided_exploration.datasets.extractors.optional import require

DATA_KINDS = ("ascii", "binary", "binary_compressed")


def read_header(path: Path) -> tuple[dict[str, list[str]], bytes]:
    """The PCD header fields and the data that follows the DATA line."""
    if not path.is_file():
        raise DataError(path, "file is missing")
    raw = path.read_bytes()
    header: dict[str, list[str]] = {}
    offset = 0
    while offset < len(raw):
        end = raw.find(b"\n", offset)
        end = len(raw) if end < 0 else end + 1
        line = raw[offset:end].decode("ascii", errors="replace").strip()
        offset = end
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            return header, raw[offset:]
    raise DataError(path, "not a PCD file: no DATA line in the header")


def check_pcd(path: Path) -> tuple[int, np.ndarray]:
    """The number of points the header declares and its viewpoint; an error when the
    data is shorter than that (open3d would silently read fewer or zero points)."""
    header, data = read_header(path)
    for key in ("FIELDS", "SIZE", "TYPE", "POINTS"):
        if key not in header:
            raise DataError(path, f"PCD header lacks {key}")
    fields = header["FIELDS"]
    if not {"x", "y", "z"} <= set(fields):
        raise DataError(path, f"PCD fields must include x y z, got {' '.join(fields)}")
    kind = header["DATA"][0].lower() if header["DATA"] else ""
    if kind not in DATA_KINDS:
        raise DataError(path, f"PCD DATA must be one of {', '.join(DATA_KINDS)}, got {kind!r}")
    try:
        points = int(header["POINTS"][0])
        sizes = [int(s) for s in header["SIZE"]]
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
        viewpoint = np.array([float(v) for v in header.get("VIEWPOINT", ["0"] * 7)[:3]])
    except (ValueError, IndexError):
        raise DataError(path, "PCD header has a non-numeric POINTS, SIZE, COUNT or VIEWPOINT") from None
    if len(sizes) != len(fields) or len(counts) != len(fields):
        raise DataError(path, "PCD header: FIELDS, SIZE and COUNT differ in length")
    if kind == "ascii":
        rows = [line.split() for line in data.splitlines() if line.strip()]
        complete = sum(len(row) == sum(counts) for row in rows)
        if complete < points or len(rows) != complete:
            raise DataError(
                path, f"truncated PCD: the header declares {points} points, the data holds {complete} complete rows"
            )
    elif kind == "binary":
        needed = points * sum(s * c for s, c in zip(sizes, counts))
        if len(data) < needed:
            raise DataError(path, f"truncated PCD: {points} points need {needed} data bytes, the file has {len(data)}")
    else:
        compressed = int.from_bytes(data[:4], "little") if len(data) >= 4 else None
        if compressed is None or len(data) < 8 + compressed:
            raise DataError(path, f"truncated PCD: compressed data shorter than its declared {compressed} bytes")
    return points, viewpoint


def extract(
    path: Path,
    normal_radius: float = 0.05,
    feature_radius: float = 0.1,
    max_nn: int = 30,
    feature_max_nn: int = 100,
    voxel_size: float = 0.0,
) -> np.ndarray:
    """33 values: the mean FPFH histogram of the points. Radii and ``voxel_size`` (the
    downsampling grid, 0 for none) are fractions of the bounding-box diagonal; ``max_nn``
    and ``feature_max_nn`` cap the neighbours of the normal and FPFH estimates."""
    o3d = require("open3d", "shape", path)
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    declared, viewpoint = check_pcd(path)
    cloud = o3d.io.read_point_cloud(str(path), format="pcd")
    if len(cloud.points) != declared:
        raise DataError(path, f"PCD declares {declared} points, open3d read {len(cloud.points)}")
    cloud = cloud.remove_non_finite_points()
    if len(cloud.points) < 3:
        raise DataError(path, f"point cloud has {len(cloud.points)} finite points, needs at least 3")
    diagonal = floats.norm(np.asarray(cloud.get_max_bound()) - np.asarray(cloud.get_min_bound()))
    if diagonal <= 0:
        raise DataError(path, "every point of the cloud is the same point")
    if voxel_size > 0:
        cloud = cloud.voxel_down_sample(voxel_size * diagonal)
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=normal_radius * diagonal, max_nn=max_nn))
    cloud.orient_normals_towards_camera_location(viewpoint)
    fpfh = o3d.pipelines.registration.compute_fpfh_feature(
        cloud, o3d.geometry.KDTreeSearchParamHybrid(radius=feature_radius * diagonal, max_nn=feature_max_nn)
    )
    descriptors = np.asarray(fpfh.data)
    if not descriptors.any():
        raise DataError(path, f"no point has neighbours within feature_radius ({feature_radius} of the diagonal)")
    return descriptors.mean(axis=1)
