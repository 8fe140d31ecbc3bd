"""The result schema: every built-in model writes the common series (and a field model its field) in its units."""

from __future__ import annotations

import pytest

from chuteline import models, schema
from chuteline.config import load_config


@pytest.mark.parametrize("name", ["reduced", "lumped"])
def test_builtin_models_write_the_schema(name):
    cfg = load_config("paper-tapes6", ["solver.t_end_s=1.0"])
    model = models.get_model(name)
    r = models.simulate(cfg, name)
    assert schema.check_result(r, model.capabilities.has_field) == []
    if model.capabilities.has_field:
        assert r.fields["tension_N"].attrs["units"] == schema.variable("tension_N").units


def test_check_result_names_what_is_missing_or_wrong():
    import numpy as np
    import xarray as xr

    from chuteline.results import SimulationResult

    r = models.simulate(load_config("paper-notape", ["solver.t_end_s=0.5"]), "reduced")
    ts = r.timeseries.drop_vars("cds_m2")
    ts["tension_pilot_end_N"].attrs["units"] = "kN"
    bad = schema.check_result(SimulationResult(config=r.config, summary=r.summary, timeseries=ts), False)
    assert "timeseries lacks cds_m2" in bad
    assert "timeseries.tension_pilot_end_N has units 'kN', not 'N'" in bad
    assert len(bad) == 2
    f = xr.Dataset({"tension_N": (("s_norm", "time"), np.zeros((2, 3)), {"units": "N"})})
    bad = schema.check_result(r.replace(fields=f), True)
    assert any("fields.tension_N has dims ('s_norm', 'time')" in b for b in bad)
    assert "fields lacks alpha" in bad


def test_variable_lookup_and_attrs():
    assert schema.attrs("tension_N") == {"units": "N", "long_name": "bundle tension"}
    assert schema.attrs("cds_m2", "drag area of the pilot chute")["long_name"] == "drag area of the pilot chute"
    with pytest.raises(KeyError, match="not a result variable"):
        schema.variable("tension_kN")
    names = [v.name for v in (*schema.SERIES, *schema.FIELD, *schema.COORDS)]
    assert len(names) == len(set(names))
