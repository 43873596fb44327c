"""Similarity scaling of a ``.tir`` file to another tyre size and load (an ESTIMATE).

With length ratio lL = r0'/r0, width ratio lW = w'/w and load ratio lF = Fz0'/Fz0:

- all Magic Formula coefficients (P*, Q*, R*, S*, L*) are kept: they are dimensionless
  (loads over FNOMIN, lengths over UNLOADED_RADIUS), so Fx/Fz, Fy/Fz, Mz/(Fz r0) as
  functions of slip and Fz/FNOMIN are those of the source; in particular Kya/Fz0 and
  Kxk/Fz0 are kept;
- lengths scale with lL (RIM_RADIUS unless given, BOTTOM_OFFST, ROAD_INCREMENT,
  ELLIPS_MAX_STEP), RIM_WIDTH with lW, ASPECT_RATIO = (r0 - rim radius)/width;
- loads scale with lF (FNOMIN, FZMIN, FZMAX);
- stiffnesses keep the deflection ratio Fz0/(C r0): VERTICAL_, LONGITUDINAL_,
  LATERAL_STIFFNESS and BOTTOM_STIFF scale with lF/lL (so relaxation lengths K/C and the
  contact patch scale with lL), YAW_STIFFNESS [N·m/rad] with lF lL;
- VERTICAL_DAMPING keeps the damping ratio of a vehicle corner of mass Fz0/g on the tyre
  spring: lF/sqrt(lL);
- tyre masses scale like the tyre's volume, lM = lL^2 lW; inertias with lM lL^2;
  the rigid-ring frequencies FREQ_* with sqrt((lF/lL)/lM);
- LONGVL and VXLOW are set for a slow robot (3 and 0.3 m/s by default); the speed
  terms (Q_V1, Q_V2, QSY3, QSY4, LMUV) are dimensionless in v/LONGVL and are kept, i.e.
  referenced to the new LONGVL;
- DAMP_VLOW (low-speed damping time, s) is set to 2 zeta / omega with zeta = 0.5 and
  omega = sqrt(Cx g / Fz0) the fore-aft mode of a corner mass Fz0/g on the carcass spring;
- pressures are kept unless ``pressure`` is given, then INFLPRES = NOMPRES = pressure and
  PRESMIN/PRESMAX scale with it (all pressure effects are relative to NOMPRES, so this
  only relabels the operating point).

The output is written in SI with the source's comments, and a header saying that it
is an estimate and how to replace it.
"""

import math
from pathlib import Path

from .tir import DIMENSIONS, read_tir, split_comment, to_si_factor

_G = 9.81
_SI_UNITS = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg", "TIME": "second"}
# section of keys that may have to be added to a source lacking them
_SECTION_OF = {"LONGVL": "MODEL", "VXLOW": "MODEL", "DAMP_VLOW": "STRUCTURAL",
               "INFLPRES": "OPERATING_CONDITIONS", "NOMPRES": "OPERATING_CONDITIONS"}


def _header(src: Path, r0: float, width: float, fnomin: float, lL: float, lF: float) -> list[str]:
    return [
        "!",
        "! ESTIMATE - not a measured or fitted tyre.",
        f"! Derived by similarity scaling (agro_mj.tyre.scaling.scale_tir) from {src.name}",
        f"! to UNLOADED_RADIUS {r0:g} m, WIDTH {width:g} m, FNOMIN {fnomin:g} N",
        f"! (length ratio {lL:.6g}, load ratio {lF:.6g}). The Magic Formula coefficients are",
        "! the source's (dimensionless); stiffnesses keep Fz0/(C r0); see docs/tyre.md.",
        "! To replace it: fit an MF 6.1 file (FITTYP 61) to measurements of this tyre",
        "! (e.g. MF-Tool, OptimumT or MATLAB tireModel.fit) and save it under this name.",
        "!",
    ]


def _fmt(value) -> str:
    return f"{value:.8g}" if isinstance(value, float) else str(value)


def _line(key: str, value, comment: str) -> str:
    return f"{key:<25}=    {_fmt(value):<15}{comment}".rstrip()


def scale_tir(src, dst, *, unloaded_radius: float, width: float, fnomin: float,
              rim_radius: float | None = None, longvl: float = 3.0, vxlow: float = 0.3,
              pressure: float | None = None, damp_vlow: float | None = None) -> Path:
    """Write ``dst``: the ``.tir`` ``src`` scaled to a tyre of ``unloaded_radius`` [m],
    ``width`` [m] and nominal load ``fnomin`` [N] by the rules of this module's docstring.
    Returns the path written (validated by reading it back)."""
    src, dst = Path(src), Path(dst)
    for name, value in (("unloaded_radius", unloaded_radius), ("width", width), ("fnomin", fnomin),
                        ("longvl", longvl), ("vxlow", vxlow)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    tir = read_tir(src)
    r0_s, w_s, f_s = tir.get("UNLOADED_RADIUS"), tir.get("WIDTH"), tir.get("FNOMIN")
    lL, lW, lF = unloaded_radius / r0_s, width / w_s, fnomin / f_s
    lM = lL * lL * lW
    rim = rim_radius if rim_radius is not None else tir.get("RIM_RADIUS", 0.0) * lL
    if not 0.0 <= rim < unloaded_radius:
        raise ValueError(f"rim_radius must be in [0, unloaded_radius), got {rim!r}")

    laws = {}
    for key in ("BOTTOM_OFFST", "ROAD_INCREMENT", "ELLIPS_MAX_STEP"):
        laws[key] = lL
    laws["RIM_WIDTH"] = lW
    for key in ("FZMIN", "FZMAX"):
        laws[key] = lF
    for key in ("VERTICAL_STIFFNESS", "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS", "BOTTOM_STIFF"):
        laws[key] = lF / lL
    laws["YAW_STIFFNESS"] = lF * lL
    laws["VERTICAL_DAMPING"] = lF / math.sqrt(lL)
    for key in ("MASS", "BELT_MASS"):
        laws[key] = lM
    for key in ("IXX", "IYY", "BELT_IXX", "BELT_IYY"):
        laws[key] = lM * lL * lL
    for key in ("FREQ_LONG", "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP"):
        laws[key] = math.sqrt(lF / lL / lM)
    if pressure is not None:
        lp = pressure / tir.get("NOMPRES", pressure)
        laws["PRESMIN"] = laws["PRESMAX"] = lp

    new = {key: tir.get(key) * factor for key, factor in laws.items() if tir.get(key) is not None}
    new.update(UNLOADED_RADIUS=unloaded_radius, WIDTH=width, FNOMIN=fnomin, RIM_RADIUS=rim,
               LONGVL=longvl, VXLOW=vxlow)
    if tir.get("ASPECT_RATIO") is not None:
        new["ASPECT_RATIO"] = (unloaded_radius - rim) / width
    if pressure is not None:
        new["INFLPRES"] = new["NOMPRES"] = pressure
    cx = new.get("LONGITUDINAL_STIFFNESS")
    if damp_vlow is None and cx:
        damp_vlow = 2.0 * 0.5 / math.sqrt(cx * _G / fnomin)
    if damp_vlow is not None:
        new["DAMP_VLOW"] = damp_vlow

    units = {k.upper(): v for k, v in tir.units.items()}
    out, section, last_key_line, done = [], None, {}, set()
    header_at = None
    for raw in src.read_text(encoding="utf-8", errors="replace").splitlines():
        stripped = raw.strip()
        if stripped.startswith("["):
            section = stripped.strip("[] ").upper()
            out.append(raw.rstrip())
            continue
        body, comment = split_comment(stripped)
        if section is None or "=" not in body or stripped[0] in "$!{":
            out.append(raw.rstrip())
            continue
        key, value = (x.strip() for x in body.split("=", 1))
        key = key.upper()
        if section == "UNITS" and key in _SI_UNITS:
            out.append(_line(key, f"'{_SI_UNITS[key]}'", comment))
        elif key in new and section != "UNITS":
            out.append(_line(key, float(new[key]), comment))
            done.add(key)
        elif key in DIMENSIONS and section != "UNITS" and to_si_factor(key, units) != 1.0:
            out.append(_line(key, float(tir.get(key, section=section)), comment))
        else:
            out.append(raw.rstrip())
        last_key_line[section] = len(out)
        if section == "MDI_HEADER":
            header_at = len(out)
    # keys the source lacks, appended to their section (created if needed)
    for key in [k for k in new if k not in done]:
        sec = _SECTION_OF.get(key)
        if sec is None:
            continue
        line = _line(key, float(new[key]), "$set by scale_tir")
        if sec in last_key_line:
            at = last_key_line[sec]
            out.insert(at, line)
            for s, n in last_key_line.items():
                if n >= at:
                    last_key_line[s] = n + 1
            if header_at is not None and header_at >= at:
                header_at += 1
        else:
            out += [f"[{sec}]", line]
            last_key_line[sec] = len(out)
    at = header_at if header_at is not None else 0
    out[at:at] = _header(src, unloaded_radius, width, fnomin, lL, lF)
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_text("\n".join(out) + "\n", encoding="utf-8")
    read_tir(dst)
    return dst
