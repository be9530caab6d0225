# SPDX-License-Identifier: BSD-3-Clause
"""roomscan: room primitives (floor, ceiling, walls, doors, tables, cupboards, windows) from 3D laser scans.

The C++ library's grid plane extraction, plane classifier, scan smoothing, simulator and SegComp scoring on numpy
arrays. Points are any (N, 3) array-like in metres: a float32 or float64 array in C order is read where it lies (no
copy on the way into C++), strided arrays and lists are converted first. An organized sweep is an (height, width, 3)
array or a Cloud from read_pcd(); its missing returns are NaN rows. The GIL is released while C++ runs, so threads
(and Dask's threaded workers) extract in parallel.

    import roomscan
    result = roomscan.extract_planes(roomscan.read_pcd("sweep.pcd"))
    for plane in result.planes:
        print(plane["class"], plane.normal, plane.d, plane["points"])

Errors: ValueError for a bad shape, value or parameter (the message names it, as the tool's do), OSError for
files that cannot be read or written.
"""

import inspect as _inspect
import warnings as _warnings

import numpy as _np

from . import _roomscan as _core

__all__ = [
    "Cloud",
    "ExtractionResult",
    "PARAMETERS",
    "Plane",
    "PlaneMap",
    "Simulation",
    "extract_planes",
    "read_pcd",
    "register",
    "segcomp",
    "simulate",
    "smooth",
    "write_pcd",
]

Cloud = _core.Cloud


def _cloud_field(cloud, name):
    """cloud.intensity, cloud.range, ...: a field of the file by name (the same as cloud["intensity"])."""
    if name.startswith("_") or name not in cloud.fields:
        raise AttributeError(f"'Cloud' object has no attribute or field '{name}' (fields: {', '.join(cloud.fields)})")
    return cloud[name]


Cloud.__getattr__ = _cloud_field


def read_pcd(path, keep_zero=False):
    """Reads a point cloud file (PCD of any encoding; PLY and x y z text also work) as the tool reads it.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    keep_zero : bool, default False
        Keep points at exactly (0, 0, 0). By default they become NaN (invalid returns), as in `roomscan extract`.

    Returns
    -------
    Cloud
        ``points`` (N, 3) float32 [m], a read-only view into the cloud (no copy; NaN rows for missing returns),
        ``shape`` (height, width), ``viewpoint`` (3,) [m] and ``orientation`` (w, x, y, z) of the PCD's
        VIEWPOINT, ``fields`` (names), and each field by name: ``cloud["intensity"]`` or ``cloud.intensity``.

    Raises
    ------
    OSError
        The file is missing or unreadable.
    ValueError
        The file is no valid cloud (the message names the line or field).
    """
    return _core._read_pcd(str(path), keep_zero)


def write_pcd(path, points, viewpoint=(0.0, 0.0, 0.0), **fields):
    """Writes a binary PCD: x, y, z from points and one field per keyword.

    Parameters
    ----------
    path : str or os.PathLike
        The file (written atomically: no partial file on failure).
    points : array-like, (N, 3) or (height, width, 3)
        The points [m]; a 3-D array gives an organized cloud (width = beams, height = scan lines).
    viewpoint : three numbers, default (0, 0, 0)
        The sensor origin stored as the PCD's VIEWPOINT [m].
    **fields : array-like, (N,) or (N, count)
        Extra fields by name, e.g. ``intensity=i, label=l``; float32, float64 and integers of 1, 2 or 4 bytes.

    Raises
    ------
    ValueError
        A field has the wrong length or a type PCD cannot store.
    OSError
        The file cannot be written.
    """
    _core._write_pcd(str(path), points, viewpoint, fields)


def _param_rows():
    return _core._param_table()


PARAMETERS = {row["name"]: row["default"] for row in _param_rows()}
"""Every parameter of the grid plane extraction (GridPlaneParams) with its default."""


class Plane(dict):
    """One extracted plane: the keys of a plane in `roomscan extract --planes` JSON, plus ``indices``.

    ``normal`` (unit, towards the sensor), ``d`` [m] (points x on the plane have normal . x = d), ``centroid`` [m],
    ``points`` (inlier count), ``area`` [m^2] (of the outline), ``rectangle`` (4 corners [m]), ``outline``
    (polygon vertices [m]), ``indices`` (int32 inlier indices into the input), ``class`` (floor, ceiling, wall, door,
    table, cupboard, window, other; "unknown" without classification), ``rms`` [m], ``eigenvalues`` [m^2], ...
    Read them as ``plane["class"]`` or as attributes: ``plane.normal`` (vectors as numpy arrays), ``plane.label``
    for the class.
    """

    _VECTORS = ("normal", "centroid", "eigenvalues", "u", "v", "rect_min", "rect_max", "rectangle", "outline")

    def __getattr__(self, name):
        key = "class" if name == "label" else name
        if key not in self:
            raise AttributeError(f"plane has no '{name}' (keys: {', '.join(self)})")
        value = self[key]
        return _np.asarray(value, dtype=_np.float64) if key in self._VECTORS else value

    def __repr__(self):
        n = self["normal"]
        return (f"<Plane {self['id']}: normal ({n[0]:.3f}, {n[1]:.3f}, {n[2]:.3f}), d {self['d']:.3f} m, "
                f"{self['points']} points, {self['area']:.2f} m2, {self['class']}>")


class ExtractionResult:
    """What extract_planes() found.

    Attributes
    ----------
    labels : numpy.ndarray, (N,) int32
        Plane id of every input point (in the input's order, rows of an organized cloud one after another), -1 for
        none.
    planes : list of Plane
        Sorted by inlier count, descending; ``planes[k]["id"] == k``.
    timing_ms : dict
        Wall time per stage [ms]: grid, ransac, grow, refine, merge, planes, total.
    stats : dict
        finite_points, cells, planar_cells, regions, noise_sigma [m], the distances used [m], ...
    parameters : dict
        Every extraction parameter as used.
    viewpoint : numpy.ndarray, (3,)
        The sensor position the normals face [m]; ``viewpoint_source`` says where it came from ("given", "file" for
        the PCD's VIEWPOINT, "rows" when the scan lines showed the sensor elsewhere).
    up : numpy.ndarray (3,) or None
        The up direction the classes were decided with (None without classification).
    """

    def __init__(self, core):
        self._core = core
        self._planes = None
        self._summary = None

    @property
    def labels(self):
        return self._core.labels

    @property
    def planes(self):
        if self._planes is None:
            self._planes = [Plane(d) for d in self._core.plane_dicts]
        return self._planes

    def _summary_doc(self):
        if self._summary is None:
            self._summary = self._core.summary()
        return self._summary

    @property
    def timing_ms(self):
        return self._summary_doc()["timing_ms"]

    @property
    def stats(self):
        return self._summary_doc()["stats"]

    @property
    def parameters(self):
        return self._summary_doc()["parameters"]

    @property
    def viewpoint(self):
        return self._core.viewpoint

    @property
    def viewpoint_source(self):
        return self._core.viewpoint_source

    @property
    def up(self):
        return self._core.up

    @property
    def warnings(self):
        """What `roomscan extract` warns of with ``up="auto"``: the planes overruling the VIEWPOINT orientation, or
        up left unsure (the classes it decides are then unknown); each is also given as a RuntimeWarning."""
        return list(self._core.warnings)

    def document(self):
        """The planes document of `roomscan extract --planes` as a dict (input, points, parameters, timing_ms,
        stats, planes, viewpoint, and with classification up and landmarks)."""
        return self._core.document()

    def to_json(self):
        """The same document as the text `roomscan extract --planes FILE` writes, byte for byte (timing aside)."""
        return self._core.document_text()

    def __len__(self):
        return self._core.plane_count

    def __repr__(self):
        return (f"<roomscan.ExtractionResult: {self._core.plane_count} planes from {len(self.labels)} points in "
                f"{self.timing_ms['total']:.1f} ms>")


def extract_planes(points, viewpoint=None, *, classify=True, up=(0.0, 0.0, 1.0), **params):
    # (The docstring and the signature are made from the parameter table below.)
    _check_parameters("extract_planes", params)
    result = ExtractionResult(_core._extract_planes(points, viewpoint, params, bool(classify), up))
    for text in result.warnings:  # (those `roomscan extract` prints; the same texts stay in result.warnings)
        _warnings.warn(f"'{result._core.input}': {text}" if result._core.input else text, RuntimeWarning, stacklevel=2)
    return result


def _extract_planes_doc():
    lines = [
        "Extracts the planes of a point cloud (grid-based segmentation, Wettach & Berns after Weingarten et al.)",
        "and names them as room primitives, as `roomscan extract --classify` does.",
        "",
        "Parameters",
        "----------",
        "points : Cloud or array-like, (N, 3) or (height, width, 3)",
        "    Points [m]. float32 and float64 arrays in C order are read in place (no copy into C++); others are",
        "    converted first.",
        "    NaN rows are missing returns (kept, labelled -1); a row that is partly NaN or infinite is refused.",
        "    A Cloud from read_pcd() is taken as the tool takes the file.",
        "viewpoint : three numbers, \"auto\", \"file\" or None, default None",
        "    Where the sensor was [m]; normals face it. None: (0, 0, 0) for an array; for a Cloud \"auto\", the",
        "    tool's default (the VIEWPOINT, unless the scan lines show the rays left from an axis >= 5 cm away).",
        "classify : bool, default True",
        "    Label each plane floor, ceiling, wall, door, table, cupboard, window or other (PlaneClassifier).",
        "up : three numbers or \"auto\", default (0, 0, 1)",
        "    Up in the cloud's frame for the classes; \"auto\" as the tool's --up auto: from the planes when",
        "    they are sure of it, else a Cloud's VIEWPOINT orientation (when not the identity) times +z.",
    ]
    for row in _param_rows():
        unit = f" [{row['unit']}]" if row["unit"] else ""
        lines.append(f"{row['name']} : {type(row['default']).__name__}, default {row['default']!r}{unit}")
        lines.append(f"    {row['help']} (Valid: {row['valid']}.)")
    lines += [
        "",
        "Returns",
        "-------",
        "ExtractionResult",
        "    labels (N int32, -1 = none), planes (list of Plane), timing_ms, stats, parameters, document().",
        "",
        "Raises",
        "------",
        "ValueError",
        "    Wrong shape, no points, no finite point, a partly NaN row, or an invalid or unknown parameter; the",
        "    message names it (e.g. \"cell_size = -0.1 is invalid: must be > 0 m\").",
    ]
    return "\n".join(lines)


def _extract_planes_signature():
    kw = _inspect.Parameter.KEYWORD_ONLY
    parameters = [
        _inspect.Parameter("points", _inspect.Parameter.POSITIONAL_OR_KEYWORD),
        _inspect.Parameter("viewpoint", _inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None),
        _inspect.Parameter("classify", kw, default=True),
        _inspect.Parameter("up", kw, default=(0.0, 0.0, 1.0)),
    ]
    parameters += [_inspect.Parameter(row["name"], kw, default=row["default"]) for row in _param_rows()]
    return _inspect.Signature(parameters)


extract_planes.__doc__ = _extract_planes_doc()
extract_planes.__signature__ = _extract_planes_signature()


def smooth(points, window=5, max_range_jump=0.05, relative_range_jump=0.0, symmetric_window=True, viewpoint=None,
           mirror_offset=0.0):
    """Smooths an organized sweep along its scan lines (ScanSmoothing): each point moves along its own ray to the
    window average of the ranges of its line, leaving depth edges sharp.

    Parameters
    ----------
    points : Cloud or array-like, (height, width, 3)
        Rows are scan lines, columns beams [m]; NaN rows are missing returns (left as they are).
    window : int, default 5
        Beams in the window (odd, >= 1).
    max_range_jump : float, default 0.05
        Neighbours whose range differs from the centre's by more than this are left out [m].
    relative_range_jump : float, default 0.0
        Part of that threshold growing with the centre's range [m per m].
    symmetric_window : bool, default True
        Neighbours count in pairs at offsets -k and +k (keeps ramps where they are).
    viewpoint : three numbers or None, default None
        Where the rays start [m]. None: for an array (0, 0, 0); for a Cloud as `roomscan smooth` takes the file
        (a sweep with range and tilt fields by its stored ranges from the mirror centre, others from the
        VIEWPOINT).
    mirror_offset : float, default 0.0
        Mirror centre above the tilt axis [m] (a Cloud with range and tilt fields only).

    Returns
    -------
    numpy.ndarray, float32
        The smoothed points: (height, width, 3) for an array, (N, 3) for a Cloud.

    Raises
    ------
    ValueError
        The points are not organized, or a parameter is invalid (the message names it).
    """
    return _core._smooth(points, viewpoint, window, max_range_jump, relative_range_jump, symmetric_window,
                         mirror_offset)


class Simulation:
    """A simulated sweep and its ground truth.

    Attributes
    ----------
    cloud : Cloud
        The sweep as read_pcd() reads the file `roomscan simulate -o` writes (fields range, tilt, beam, line).
    points : numpy.ndarray, (N, 3) float32
        Its points [m] (NaN rows: no return); ``shape`` (height, width) = (scan lines, beams).
    truth : numpy.ndarray, (N,) int32
        Scene face id of every point on a significant planar face, -1 otherwise (for segcomp()).
    truth_planes : list of dict
        Every planar face hit: id, name, class, normal, d [m], points, cells, significant.
    """

    def __init__(self, cloud, truth, truth_planes):
        self.cloud = cloud
        self.truth = truth
        self.truth_planes = truth_planes

    @property
    def points(self):
        return self.cloud.points

    @property
    def shape(self):
        return self.cloud.shape

    @property
    def viewpoint(self):
        return self.cloud.viewpoint

    def __repr__(self):
        h, w = self.shape
        return f"<roomscan.Simulation: {h} x {w} beams, {len(self.truth_planes)} faces hit>"


def simulate(scene="office", seed=1, noise=0.01, pose=None, scanner="lms200", tilt_min=-40.0, tilt_max=40.0,
             threads=1):
    """Simulates one sweep of the tilting laser scanner, as `roomscan simulate` does.

    Parameters
    ----------
    scene : str, default "office"
        A built-in scene (office, corridor, hall) or a scene .json file.
    seed : int, default 1
        Seed of the range noise: same seed, same sweep.
    noise : float, default 0.01
        Gaussian range noise sigma [m].
    pose : (x, y, z, yaw) or None, default None
        Scanner pose in the scene [m, m, m, deg]; None: the scene's.
    scanner : str, default "lms200"
        2D scanner preset: lms200, urg04lx, s300.
    tilt_min, tilt_max : float, default -40, 40
        Sweep limits [deg], within the unit's +-45.
    threads : int, default 1
        Ray-casting threads (0 = all cores); the sweep does not depend on it.

    Returns
    -------
    Simulation
        ``cloud``, ``points``, ``truth`` (face id per point), ``truth_planes``.
    """
    cloud, truth, planes = _core._simulate(str(scene), seed, noise, pose, scanner, tilt_min, tilt_max, threads)
    return Simulation(cloud, truth, planes)


def segcomp(labels, truth, tolerance=0.8, points=None):
    """Scores plane labels against ground truth (Hoover et al.'s SegComp, as `roomscan eval`).

    Parameters
    ----------
    labels : array-like, (N,) int
        Predicted plane id per point, -1 = none (ExtractionResult.labels).
    truth : array-like, (N,) int
        Ground-truth region per point, -1 = none (Simulation.truth).
    tolerance : float, default 0.8
        Overlap tolerance T in (0.5, 1] [fraction of a region's points].
    points : Cloud, array-like (N, 3) or None
        With points, the mean angle between the PCA normals of correct pairs is measured too [deg].

    Returns
    -------
    dict
        precision, recall, f1, correct (pairs with overlap and angle_deg), over_segmented, under_segmented, missed, noise,
        dont_care, ground_truth_regions, detected_regions, mean_angle_deg.
    """
    return _core._segcomp(labels, truth, tolerance, points)


def register(source, target, guess=None, up=(0.0, 0.0, 1.0), max_tilt_deg=30.0):
    """The pose of one sweep in the frame of another from their planes (registerPlanes: Pathak et al. 2010, with
    unknown correspondences), as `roomscan register` finds it.

    Extract both sweeps with ``outline="hull"`` (as the tool does): hull outlines keep coplanar furniture apart.

    Parameters
    ----------
    source, target : ExtractionResult
        The planes of the sweep to place and of the reference sweep (each in its own sensor frame).
    guess : (4, 4) array-like or None, default None
        The source pose in the target frame (odometry); None searches every hypothesis.
    up : three numbers, default (0, 0, 1)
        Both sensors' up in their own frames.
    max_tilt_deg : float, default 30
        Without a guess: rotations tilting the source's up more than this from the target's are not searched [deg].

    Returns
    -------
    dict
        ``pose`` (4 x 4: source points into the target frame), ``covariance`` (6 x 6: rotation x, y, z [rad], then
        translation [m]), ``matched`` ((source id, target id) pairs), ``unconstrained_translation`` /
        ``unconstrained_rotation`` (unit directions no plane fixes), ``converged``, ``reason`` (why not), ``rms`` [m],
        ``explained`` (share of plane area), ``score`` [m^2].

    Raises
    ------
    ValueError
        A bad guess, up or max_tilt_deg.
    """
    for name, result in (("source", source), ("target", target)):
        if not isinstance(result, ExtractionResult):
            raise ValueError(f"{name} must be an ExtractionResult (from extract_planes), got {type(result).__name__}")
    return _core._register(source._core, target._core, guess, up, max_tilt_deg)


class PlaneMap:
    """A map of plane landmarks built sweep after sweep (roomscan::PlaneMap, as `roomscan map` builds it).

    Each add_sweep() extracts the sweep's planes, registers them against the map (with a guess: near it; without:
    searched freely and within a step of the last pose), joins them to the coplanar map planes they overlap and fuses
    them; when a sweep sees a plane again that an older sweep saw, poses and planes are optimized together (Ceres).
    The first sweep defines the map frame. Not to be used from two threads at once.

        m = roomscan.PlaneMap()
        for path in sorted(glob.glob("path/sweep_*.pcd")):
            m.add_sweep(roomscan.read_pcd(path))
        m.classify()
        print(len(m.planes), [p["pose"] for p in m.poses])
    """

    def __init__(self, _core_map=None, *, shapes=False, up=None, **params):
        """``shapes=True`` keeps cylinder landmarks too (each sweep's cylinders fused across sweeps; ``up``, three
        numbers in the map frame, searches upright axes first, None any axis), and classify() then composes the
        cuboids of the map planes, as `roomscan map --shapes`. Other keywords: the plane extraction of every sweep,
        those of extract_planes (``roomscan.PARAMETERS``) with ``outline="hull"`` by default (hull outlines keep
        coplanar desks apart), e.g. ``threads=0`` for all cores as `roomscan map --threads 0`; the map's output does
        not depend on the threads."""
        self._core = (_core_map if _core_map is not None
                      else _core._PlaneMap(_check_parameters("PlaneMap", params), bool(shapes), up))

    def add_sweep(self, points, guess=None, viewpoint=None):
        """Registers, associates and fuses one sweep.

        Parameters
        ----------
        points : Cloud or array-like (N, 3) / (height, width, 3)
            The sweep in its sensor frame [m] (NaN rows allowed).
        guess : (4, 4) array-like or None, default None
            Its pose in the map frame (e.g. the last pose times the odometry step); None searches every hypothesis.
        viewpoint : three numbers or None, default None
            The sensor position [m]; None: a Cloud's VIEWPOINT (as `roomscan map` takes a file), (0, 0, 0) for an
            array.

        Returns
        -------
        dict
            ``converged`` (False: skipped, the map is unchanged, ``reason`` says why), ``pose`` (4 x 4, in the map
            frame), ``labels`` (map plane id per point, -1 none), with ``shapes=True`` ``cylinder_labels`` (map
            cylinder id per point, -1 none), ``planes``, ``joined``, ``created``, ``merged``, ``optimized``,
            ``timing_ms``.
        """
        return self._core.add_sweep(points, viewpoint, guess)

    def classify(self, up=(0.0, 0.0, 1.0)):
        """Names the map planes (floor, ceiling, wall, ...); up in the map frame, or "auto" (from the planes)."""
        self._core.classify(up)

    @property
    def planes(self):
        """The map planes as dicts: id, normal, d [m], centroid [m], points, area [m^2], outline, sweeps, class, ..."""
        return self._core.document()["planes"]

    @property
    def poses(self):
        """Per registered sweep: ``sweep`` (its index) and ``pose`` (4 x 4, sweep points into the map frame)."""
        return self._core.poses

    def resolve(self, plane_id):
        """The id a plane id given out earlier has now (planes merge); -1 for unknown ids."""
        return self._core.resolve(plane_id)

    def final_labels(self, points, labels, sweep):
        """The labels add_sweep() gave the points of sweep ``sweep`` (its index), as the final map has them: what
        `roomscan map` writes to labels/. An id is resolved through later merges (-1 for a landmark since removed),
        and a point then without a plane takes the nearest map plane within 3 sigma of its points and 5 cm of its
        outline, if that plane takes at least two grid cells' worth of them: a door jamb that only a later stop
        mapped.

        Parameters
        ----------
        points : Cloud or array-like (N, 3)
            The sweep as given to add_sweep(), in its sensor frame.
        labels : array-like (N,) of int
            add_sweep()'s ``labels`` for it.
        sweep : int
            Its index (``result["sweep"]``); all -1 for a sweep that was skipped.

        Returns
        -------
        numpy.ndarray (N,) of int32
        """
        return self._core.final_labels(points, labels, int(sweep))

    def document(self):
        """The map as the map.json of `roomscan map` holds it: planes with observations, poses, merges, stats."""
        return self._core.document()

    def save(self, path):
        """Writes the map's JSON (no partial file on failure). \raises OSError"""
        self._core.save(str(path))

    @property
    def cylinders(self):
        """The cylinder landmarks (``shapes=True``) as dicts: id, axis_point [m], axis, radius [m], extent (along
        the axis from axis_point [m]), points, sweeps, observations."""
        return self._core.document()["cylinders"]

    @property
    def cuboids(self):
        """The cuboids the last classify() composed of the map planes (``shapes=True``): id, center, size, axes,
        planes, class."""
        return self._core.document()["cuboids"]

    @classmethod
    def load(cls, path, *, shapes=False, up=None, **params):
        """A map saved by save() or by `roomscan map` (map.json), to go on with; keywords as PlaneMap()'s for the
        sweeps added from now on. \raises OSError, ValueError"""
        return cls(_core._PlaneMap.load(str(path), _check_parameters("PlaneMap", params), bool(shapes), up))


def _check_parameters(caller, params):
    """params, the extraction keywords of caller. \raises ValueError naming those that are no parameter"""
    unknown = [name for name in params if name not in PARAMETERS]
    if unknown:
        raise ValueError(f"{caller}: unknown parameter(s) {', '.join(unknown)} (known: {', '.join(PARAMETERS)})")
    return params
