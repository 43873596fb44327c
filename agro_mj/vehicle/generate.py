"""``agro-mj vehicle new``: one parameter file -> a complete vehicle folder.

    >>> from agro_mj.vehicle.generate import new_vehicle
    >>> folder = new_vehicle("my_robot", "params.toml", "vehicles/")      # doctest: +SKIP
    >>> agro_mj.simulate("dlc", vehicle=folder / "vehicle.toml")          # doctest: +SKIP

``DIR/NAME/`` receives ``NAME.xml``, ``scene.xml``, ``scene_mujoco_contact.xml``,
``vehicle.toml``, the tyre file (copied), ``params.toml`` (copied), the visual meshes
under ``assets/`` (copied), ``README.md`` (every value with its source) and
``thumbnail.png`` (MuJoCo's off-screen renderer, installed by ``viz``). Everything is validated before a file
is written, and the folder is checked by loading it back (`agro_mj.vehicle.load`).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco

from agro_mj.vehicle.errors import VehicleError
from agro_mj.vehicle.loader import load
from agro_mj.vehicle.schema import Vehicle
from agro_mj.vehicle.design import Design, design
from agro_mj.vehicle.documents import readme, vehicle_toml
from agro_mj.vehicle.mjcf_writer import MESH_DIR, robot_xml, scene_xml
from agro_mj.vehicle.params import read_params
from agro_mj.vehicle.thumbnails import THUMBNAIL_RENDERER

THUMBNAIL = "thumbnail.png"
PARAMS = "params.toml"


def new_vehicle(name: str, params, out, *, thumbnail: bool = True, overwrite: bool = True) -> Path:
    """Write the vehicle ``name`` described by the parameter file ``params`` into
    ``out/name/``; returns that folder. Raises `VehicleError` (naming the key, value and
    allowed range) before anything is written when a value does not fit."""
    if not name.isidentifier():
        raise VehicleError(f"vehicle name {name!r} must be an identifier (letters, digits, _; it names the MJCF)")
    d = design(read_params(params))
    folder = Path(out) / name
    if folder.exists() and not overwrite:
        raise VehicleError(f"{folder} exists (pass overwrite=True to replace its generated files)")
    texts = render_texts(name, d)
    folder.mkdir(parents=True, exist_ok=True)
    for file, text in texts.items():
        (folder / file).write_text(text, encoding="utf-8")
    _copy(d.params["wheel.tyre"], folder / d.params["wheel.tyre"].name)
    _copy(d.params.path, folder / PARAMS)
    for mesh in {m.file for m in d.params.meshes}:
        (folder / MESH_DIR).mkdir(exist_ok=True)
        _copy(mesh, folder / MESH_DIR / mesh.name)
        for extra in ("LICENSE", "PROVENANCE.md", "package.xml"):
            if (mesh.parent / extra).is_file():
                _copy(mesh.parent / extra, folder / MESH_DIR / extra)
    vehicle = load(str(folder / "vehicle.toml"))
    mujoco.MjModel.from_xml_path(str(folder / "scene_mujoco_contact.xml"))
    if thumbnail:
        _thumbnail(vehicle, d, folder / THUMBNAIL)
    return folder


def render_texts(name: str, d: Design) -> dict[str, str]:
    """File name -> text of every generated text file."""
    tyre = d.params["wheel.tyre"].name
    notes = []
    licence_dirs = sorted({m.file.parent for m in d.params.meshes})
    for folder in licence_dirs:
        if (folder / "PROVENANCE.md").is_file():
            notes.append(f"Meshes in `{MESH_DIR}/`: see `{MESH_DIR}/PROVENANCE.md` (origin, licence, commit).")
    if d.params.meshes:
        notes.append("They are drawn in group 2 with no mass (density 0) and no contact (contype 0); "
                     "the mass-carrying primitives " + ("of the wheels move to group 3 (hidden)."
                                                        if any(m.body.startswith("wheel_") for m in d.params.meshes)
                                                        else "stay visible."))
    return {
        f"{name}.xml": robot_xml(name, d),
        "scene.xml": scene_xml(name, d),
        "scene_mujoco_contact.xml": scene_xml(name, d, mujoco_contact=True),
        "vehicle.toml": vehicle_toml(name, d, tyre),
        "README.md": readme(name, d, tyre, notes),
    }


def _copy(src: Path, dst: Path) -> None:
    if Path(src).resolve() != Path(dst).resolve():
        shutil.copyfile(src, dst)


def _thumbnail(vehicle: Vehicle, d: Design, path: Path) -> Path:
    from agro_mj.vehicle.mjcf_writer import thumbnail_camera

    if not THUMBNAIL_RENDERER:
        raise VehicleError(f"cannot render {path}: no renderer installed (import viz first, or pass thumbnail=False / "
                           "--no-thumbnail)")
    try:
        return THUMBNAIL_RENDERER[0](vehicle.scene_path, thumbnail_camera(d), path)
    except Exception as exc:  # no GL context: say how to get one
        raise VehicleError(f"cannot render {path}: {exc} (set MUJOCO_GL=egl, or pass --no-thumbnail)") from exc
