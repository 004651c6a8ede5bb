"""The bogie on a rough track (issue 17, sections 1 and 3): statics, contacts, and the
time-domain Welch PSD against the frequency-domain |H|^2 x track PSD."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.errors import InvalidParameterError
from coilspring.vehicle import (Bogie, TrackSpec, VehicleParameters, chain_block, frequency_domain_psd, linear_block,
                                ride_profile, simulate_ride, welch_expectation)

SPEC = cs.presets.paper()
V = 160 / 3.6


def top_forces(bogie, values):
    return sum(values[f"spring{i + 1}:force_top"] for i in range(len(bogie.springs)))


def test_static_loads_of_linear_springs_are_the_weights():
    p = VehicleParameters()
    bog = Bogie(p, [linear_block(SPEC) for _ in range(8)])
    st = dict(zip([q.name for q in bog.probes], bog.static_outputs()))
    weight_on_springs = (p.car_body_part + p.bogie_mass) * p.gravity
    k = cs.LinearSpring(SPEC).rate
    for i in range(8):
        assert st[f"spring{i + 1}:force_top"] == pytest.approx(weight_on_springs / 8, rel=1e-12)
    wheel = (weight_on_springs + 2 * p.wheelset_mass * p.gravity) / 4
    assert st["seat_bottom_ws1_disp"] == pytest.approx(-wheel / p.hertz_stiffness(), rel=1e-12)
    assert st["seat_top_ws1_disp"] - st["seat_bottom_ws1_disp"] == pytest.approx(-weight_on_springs / 8 / k, rel=1e-12)
    # Hertz: P = (delta / G)^1.5 linearised at the wheel load
    G = 3.86e-8 * p.wheel_radius ** -0.115
    P = p.wheel_load()
    assert p.hertz_stiffness() == pytest.approx(1.5 * P ** (1 / 3) / G)


@pytest.mark.parametrize("car_body_mass", [32000.0, 90000.0])
def test_chain_springs_carry_the_weight_with_and_without_closed_coils(car_body_mass):
    # With 90 t the static compression (~0.12 m) exceeds the chain's closing travel (~0.114 m):
    # coil contacts close, and their forces must reach the seat forces (force balance on the frame).
    p = VehicleParameters(car_body_mass=car_body_mass)
    chains = [chain_block(SPEC, n_masses=8, contact=True) for _ in range(8)]
    bog = Bogie(p, chains)
    q = bog.static_state()
    closed = sum(1 for g in bog.contacts if g.gap0 + np.asarray(g.a_free) @ q < 0)
    assert (closed > 0) == (car_body_mass > 50000)
    st = dict(zip([pr.name for pr in bog.probes], bog.static_outputs()))
    top_seat_mass = chains[0].M[-1, -1]
    expected = (p.car_body_part + p.bogie_mass + 8 * top_seat_mass) * p.gravity
    total = sum(st[f"spring{i + 1}:force_top"] for i in range(8))
    assert total == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("model, duration", [("linear", 120.0), ("chain", 60.0)])
def test_welch_psd_matches_frequency_domain_within_1_db(model, duration):
    # Linear coupled system (no coil contact): the time-domain Welch PSD (Hann, 2 s segments,
    # 50 % overlap) against |H(f)|^2 x track PSD, seen through the same window (the estimator's
    # expectation, computed from H and the synthesis lines only). 2-200 Hz.
    p = VehicleParameters()
    blocks = [linear_block(SPEC) if model == "linear" else chain_block(SPEC, n_masses=8, contact=False)
              for _ in range(8)]
    bog = Bogie(p, blocks)
    track = TrackSpec("german-low", seed=2)
    prof = ride_profile(track, V, duration, p.half_wheelbase)
    ride = simulate_ride(bog, prof, V, duration, sample_rate=1000.0)
    names = ["spring1:force_top", "spring5:force_bottom", "seat_bottom_ws1_acc", "seat_top_ws2_acc",
             [n for n in ride.values if n.startswith("spring1:tau")][0]]
    f, _ = ride.psd(names[0], segment=2.0)
    band = (f >= 2.0) & (f <= 200.0)
    expected = welch_expectation(bog, prof, V, ride.sample_rate, 2.0, f[band], names)
    for name in names:
        _, P = ride.psd(name, segment=2.0)
        error_db = 10 * np.log10(P[band] / expected[name])
        assert np.max(np.abs(error_db)) < 1.0, name
    # The unsmoothed |H|^2 S agrees too where the 0.5 Hz resolution is fine against the
    # spectrum's features: the axle-box acceleration above 20 Hz.
    plain = frequency_domain_psd(bog, track, V, f[band], ["seat_bottom_ws1_acc"])["seat_bottom_ws1_acc"]
    _, P = ride.psd("seat_bottom_ws1_acc", segment=2.0)
    hi = f[band] > 20.0
    assert np.max(np.abs(10 * np.log10(P[band][hi] / plain[hi]))) < 1.0


def test_bad_vehicle_parameters():
    with pytest.raises(InvalidParameterError, match="vehicle.bogie_mass"):
        VehicleParameters(bogie_mass=-1.0)
    with pytest.raises(InvalidParameterError, match="vehicle.colour"):
        VehicleParameters.from_dict({"colour": "red"})
    with pytest.raises(InvalidParameterError, match="springs"):
        Bogie(VehicleParameters(), [linear_block(SPEC)])


@pytest.fixture(scope="module")
def flexible_coarse():
    solid = cs.SolidModel(SPEC, mesh=dict(section_divisions=6, segments_per_coil=16))
    return cs.FlexibleModel(solid, fmax=300.0)


def test_flexible_springs_in_the_bogie(flexible_coarse):
    from coilspring.vehicle import flexible_block

    p = VehicleParameters()
    blocks = [flexible_block(flexible_coarse) for _ in range(8)]
    bog = Bogie(p, blocks)
    assert bog.free_count == 5 + 8 * len(flexible_coarse.frequencies)
    st = dict(zip([q.name for q in bog.probes], bog.static_outputs()))
    # Vertical balance of frame and car body: the springs' top reactions carry the sprung weight
    # and the share of each spring's weight its mass matrix lumps on the top seat.
    top_share = (blocks[0].M @ blocks[0].rigid)[-1]
    expected = (p.car_body_part + p.bogie_mass + 8 * top_share) * p.gravity
    assert sum(st[f"spring{i + 1}:force_top"] for i in range(8)) == pytest.approx(expected, rel=1e-9)
    # The recovered static stress at the gauge point equals the flexible model's own recovery
    # of the same reduced state (seat compression and modal coordinates from the vehicle).
    q = bog.static_state()
    u = bog._maps[0] @ q
    s = np.zeros(flexible_coarse.size)
    nb = len(flexible_coarse.kept_master_dofs)
    s[nb:] = u[:-2]
    s[flexible_coarse.coordinate("bottom_uz")], s[flexible_coarse.coordinate("top_uz")] = u[-2], u[-1]
    own = flexible_coarse.stress(s)["components"][0]
    point = flexible_coarse.point_names[0]
    ours = [st[f"spring1:{c}:{point}"] for c in ("xx", "yy", "zz", "xy", "yz", "zx")]
    assert np.allclose(ours, own, rtol=1e-9, atol=1e-9 * np.abs(own).max())
    # A short ride runs on the exact integrator; its linear system gives the frequency-domain PSD.
    prof = ride_profile(TrackSpec("german-low", seed=1), V, 0.5, p.half_wheelbase)
    ride = simulate_ride(bog, prof, V, 0.5, sample_rate=2000.0)
    assert np.all(np.isfinite(ride.values["spring1:force_top"]))
    assert abs(np.mean(ride.values["spring1:force_top"]) / st["spring1:force_top"] - 1) < 0.05


def test_beam_springs_carry_the_weight():
    from coilspring.vehicle import beam_block

    p = VehicleParameters()
    blocks = [beam_block(SPEC, elements_per_coil=8) for _ in range(8)]
    bog = Bogie(p, blocks)
    st = dict(zip([q.name for q in bog.probes], bog.static_outputs()))
    expected = (p.car_body_part + p.bogie_mass + 8 * (blocks[0].M @ blocks[0].rigid)[-1]) * p.gravity
    assert sum(st[f"spring{i + 1}:force_top"] for i in range(8)) == pytest.approx(expected, rel=1e-9)
