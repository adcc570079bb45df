"""Making a downloaded robot description's geometry usable by Drake's SceneGraph.

Drake 1.51 registers proximity (collision) geometry only from OBJ and VTK meshes: an STL, DAE or
PLY collision mesh makes the parser fail ("MakeConvexHull only applies to .obj, .vtk, and .gltf
meshes"). Visual meshes of those formats register silently (the renderers skip them). Most
published URDFs use STL collision meshes, so the simulated plant loads a rewritten copy of the
model: STL collision meshes converted to OBJ, other unusable collision meshes and references to
missing files dropped, every remaining mesh reference made an absolute file:// URI. Everything
else in the file, `drake:` tags and namespace declarations included, is kept as written
(`diagrams/model_xml.py`). The user's files are never written; converted meshes live in a
temporary folder for the life of the process.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import pathlib
import shutil
import tempfile

import numpy as np

from opspace.diagrams import model_xml

log = logging.getLogger("opspace")

PROXIMITY_MESH_SUFFIXES = {".obj", ".vtk"}

_cache_dir: pathlib.Path | None = None


def _cache() -> pathlib.Path:
    global _cache_dir
    if _cache_dir is None:
        _cache_dir = pathlib.Path(tempfile.mkdtemp(prefix="opspace_meshes_"))
        atexit.register(shutil.rmtree, _cache_dir, ignore_errors=True)
    return _cache_dir


def read_stl(path: pathlib.Path) -> np.ndarray:
    """Triangles of a binary or ASCII STL file, shape (T, 3, 3)."""
    data = path.read_bytes()
    if len(data) >= 84:
        count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
        if 84 + 50 * count == len(data):
            record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
            return np.frombuffer(data, dtype=record, count=count, offset=84)["vertices"].astype(float)
    vertices = [
        [float(x) for x in line.split()[1:4]]
        for line in data.decode("ascii", errors="replace").splitlines()
        if line.strip().startswith("vertex")
    ]
    if not vertices or len(vertices) % 3:
        raise ValueError(f"mesh {str(path)!r} is not a readable STL file")
    return np.asarray(vertices, dtype=float).reshape(-1, 3, 3)


def stl_to_obj(source: pathlib.Path, destination: pathlib.Path) -> None:
    """Writes the STL's triangles as an OBJ with shared vertices and per-face normals."""
    triangles = read_stl(source)
    points, inverse = np.unique(np.round(triangles.reshape(-1, 3), 9), axis=0, return_inverse=True)
    faces = inverse.reshape(-1, 3)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    keep = (lengths > 0) & (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces, normals = faces[keep], normals[keep] / lengths[keep, None]
    if len(faces) == 0:
        raise ValueError(f"mesh {str(source)!r} has no triangles")
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in points]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in normals]
    lines += [f"f {a + 1}//{k} {b + 1}//{k} {c + 1}//{k}" for k, (a, b, c) in enumerate(faces, start=1)]
    destination.write_text("\n".join(lines) + "\n")


def resolve_mesh_uri(uri: str, model_path: pathlib.Path, package_map) -> pathlib.Path | None:
    """Local path of a mesh reference (package://, model://, file://, relative or absolute)."""
    uri = uri.strip()
    for scheme in ("package://", "model://"):
        if uri.startswith(scheme):
            package, _, relative = uri[len(scheme) :].partition("/")
            if not package_map.Contains(package):
                return None
            return pathlib.Path(package_map.GetPath(package)) / relative
    if uri.startswith("file://"):
        return pathlib.Path(uri[len("file://") :])
    path = pathlib.Path(uri)
    return path if path.is_absolute() else (model_path.parent / path).resolve()


def _mesh_reference(element):
    """(node, attribute-or-None) that holds the mesh file of a <visual>/<collision>, or None."""
    mesh = element.find("geometry/mesh")
    if mesh is None:
        return None
    if mesh.get("filename") is not None:  # URDF
        return mesh, "filename"
    uri = mesh.find("uri")  # SDFormat
    return (uri, None) if uri is not None and uri.text else None


def needs_rewrite(model_path: pathlib.Path, package_map, root=None) -> bool:
    """Whether SceneGraph would reject some geometry of the model file (or of its parsed `root`)."""
    root = model_xml.parse(model_path).getroot() if root is None else root
    for role in ("collision", "visual"):
        for element in root.iter(role):
            reference = _mesh_reference(element)
            if reference is None:
                continue
            node, attribute = reference
            uri = node.get(attribute) if attribute else node.text
            path = resolve_mesh_uri(uri, model_path, package_map)
            if path is None or not path.is_file():
                return True
            if role == "collision" and path.suffix.lower() not in PROXIMITY_MESH_SUFFIXES:
                return True
    return False


def rewrite_geometry(root, model_path: pathlib.Path, package_map) -> None:
    """Makes the parsed model's geometry acceptable to SceneGraph, in place (see the module doc)."""
    converted, dropped = [], []
    for parent in list(root.iter()):
        for element in list(parent):
            if element.tag not in ("collision", "visual"):
                continue
            reference = _mesh_reference(element)
            if reference is None:
                continue
            node, attribute = reference
            uri = node.get(attribute) if attribute else node.text
            path = resolve_mesh_uri(uri, model_path, package_map)
            if path is None or not path.is_file():
                parent.remove(element)
                dropped.append(f"{uri} (missing)")
                continue
            suffix = path.suffix.lower()
            if element.tag == "collision" and suffix not in PROXIMITY_MESH_SUFFIXES:
                if suffix == ".stl":
                    key = hashlib.sha1(str(path).encode()).hexdigest()[:12]
                    obj = _cache() / f"{key}_{path.stem}.obj"
                    if not obj.exists():
                        stl_to_obj(path, obj)
                    path = obj
                    converted.append(uri)
                else:
                    parent.remove(element)
                    dropped.append(f"{uri} ({suffix} collision)")
                    continue
            if attribute:
                node.set(attribute, path.as_uri())
            else:
                node.text = path.as_uri()
    if converted:
        log.info("%s: %d STL collision meshes converted to OBJ for Drake", model_path.name, len(converted))
    if dropped:
        log.warning(
            "%s: the simulated plant leaves out %d geometry elements Drake cannot use: %s",
            model_path.name,
            len(dropped),
            ", ".join(dropped[:4]) + (", ..." if len(dropped) > 4 else ""),
        )


def make_references_absolute(root, model_path: pathlib.Path) -> None:
    """Turns every relative mesh or include reference into an absolute file:// URI, in place.

    A rewritten copy lives in another folder than the file it copies; `package://` and
    `model://` references resolve through the package map and stay as they are.
    """
    for mesh in root.iter("mesh"):
        if mesh.get("filename") is not None:
            mesh.set("filename", _absolute(mesh.get("filename"), model_path))
        uri = mesh.find("uri")
        if uri is not None and uri.text:
            uri.text = _absolute(uri.text, model_path)
    for include in root.iter("include"):
        uri = include.find("uri")
        if uri is not None and uri.text:
            uri.text = _absolute(uri.text, model_path)


def _absolute(uri: str, model_path: pathlib.Path) -> str:
    text = uri.strip()
    if "://" in text:
        return uri
    path = pathlib.Path(text)
    return (path if path.is_absolute() else (model_path.parent / path).resolve()).as_uri()


def write_copy(tree, model_path: pathlib.Path, *, tag: str = "") -> pathlib.Path:
    """Writes a rewritten model beside the converted meshes; returns its path."""
    key = hashlib.sha1(f"{model_path}|{tag}".encode()).hexdigest()[:12]
    copy = _cache() / f"{key}_{model_path.name}"
    model_xml.write(tree, copy)
    return copy


def rewrite_for_scene_graph(model_path: pathlib.Path, package_map) -> pathlib.Path:
    """Writes a copy of the model whose geometry SceneGraph accepts; returns its path."""
    tree = model_xml.parse(model_path)
    rewrite_geometry(tree.getroot(), model_path, package_map)
    make_references_absolute(tree.getroot(), model_path)
    return write_copy(tree, model_path)
