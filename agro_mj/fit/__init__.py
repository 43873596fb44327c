"""Calibration from field data: the tyre, the soil and the robot (docs/calibration.md).

``fit_tyre(data, base)`` fits Magic Formula 6.1 coefficients to wheel-force measurements,
``fit_soil(plate=..., shear=...)`` Bekker-Wong-Janosi parameters to bevameter tests and
``fit_vehicle(log, params)`` chosen robot parameters to a driving log, each with bounds
and a robust loss (``scipy.optimize.least_squares``); ``agro-mj fit ...`` mirrors them.
The names are loaded on first use, so that the command line starts without SciPy.
"""

__all__ = ["FitDataError", "SoilFit", "TyreFit", "VehicleFit", "fit_soil", "fit_tyre", "fit_vehicle"]

_MODULES = {"FitDataError": "data", "SoilFit": "soil", "fit_soil": "soil", "TyreFit": "tyre", "fit_tyre": "tyre",
            "VehicleFit": "vehicle", "fit_vehicle": "vehicle"}


def __getattr__(name):
    if name not in _MODULES:
        raise AttributeError(f"module 'agro_mj.fit' has no attribute {name!r}")
    from importlib import import_module

    return getattr(import_module(f"agro_mj.fit.{_MODULES[name]}"), name)
