"""simreg_drake.plants.model_errors: the plant's mass scaled and its links' COM moved, seeded, the nominal kept."""

import numpy as np
import pytest

from simreg_drake.errors import ConfigError
from simreg_drake.plants import mighty
from simreg_drake.plants.model_errors import apply_inertias, com_shifts, perturbed_inertias


def test_mass_scale_scales_the_total_mass_and_keeps_the_nominal_default():
    """mass_scale 1.1: the context's total mass is 1.1 x mighty's; the plant's defaults (the controller's) are untouched."""
    plant = mighty.make_mighty_plant()
    instance = plant.GetModelInstanceByName("mighty")
    ctx = plant.CreateDefaultContext()
    nominal = plant.CalcTotalMass(ctx)
    apply_inertias(plant, ctx, perturbed_inertias(plant, instance, 1.1, 0.0, 0))
    assert plant.CalcTotalMass(ctx) == pytest.approx(1.1 * nominal)
    assert plant.CalcTotalMass(plant.CreateDefaultContext()) == pytest.approx(nominal)
    assert nominal == pytest.approx(5.531, abs=1e-3)


def test_com_shifts_are_at_most_the_bound_and_seeded():
    """Each link's COM moves by at most 5 mm (and by more than 1 mm for most), the same for the same seed."""
    plant = mighty.make_mighty_plant()
    instance = plant.GetModelInstanceByName("mighty")
    inertias = perturbed_inertias(plant, instance, 1.0, 0.005, 7)
    moved = [np.linalg.norm(M.get_com() - plant.get_body(i).default_com()) for i, M in inertias.items()]
    assert len(moved) == 21  # every massive link
    assert max(moved) <= 0.005 + 1e-12 and np.median(moved) > 0.001
    for i, M in inertias.items():
        assert M.get_mass() == pytest.approx(plant.get_body(i).default_mass())
    again = perturbed_inertias(plant, instance, 1.0, 0.005, 7)
    assert all(np.array_equal(again[i].get_com(), M.get_com()) for i, M in inertias.items())
    other = perturbed_inertias(plant, instance, 1.0, 0.005, 8)
    assert not all(np.array_equal(other[i].get_com(), M.get_com()) for i, M in inertias.items())
    # The whole-body COM moves by less than the largest link shift.
    ctx = plant.CreateDefaultContext()
    c0 = plant.CalcCenterOfMassPositionInWorld(ctx)
    apply_inertias(plant, ctx, inertias)
    assert 0.0 < np.linalg.norm(plant.CalcCenterOfMassPositionInWorld(ctx) - c0) < 0.005


def test_no_model_error_changes_nothing_and_bad_values_are_refused():
    """Scale 1 and no shift: no inertia to set; a scale <= 0 is refused."""
    plant = mighty.make_mighty_plant()
    instance = plant.GetModelInstanceByName("mighty")
    assert perturbed_inertias(plant, instance, 1.0, 0.0, 0) == {}
    with pytest.raises(ConfigError, match="mass_scale"):
        perturbed_inertias(plant, instance, 0.0, 0.0, 0)
    assert np.all(np.linalg.norm(com_shifts(50, 0.002, 1), axis=1) <= 0.002)
