"""Tests of dynlib.plots: each plotted line carries the data it claims, checked against
an independent computation (the model's own inverse dynamics, hand values)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from dynlib import lagrange, models, numeric_models, plots, simulate  # noqa: E402


@pytest.fixture(scope="module")
def arm():
    form = lagrange.manipulator_form(models.two_link_arm())
    return numeric_models.numeric_model(form, {"m1": 2.0, "m2": 1.0, "d1": 1.0, "d2": 0.8, "g": 9.81})


@pytest.fixture(scope="module")
def motion():
    t = np.linspace(0.0, 2.0, 41)
    q = np.column_stack([np.sin(t), 0.5 * np.cos(2 * t)])
    qd = np.column_stack([np.cos(t), -np.sin(2 * t)])
    qdd = np.column_stack([-np.sin(t), -2 * np.cos(2 * t)])
    return t, q, qd, qdd


def test_torque_split_total_is_the_models_inverse_dynamics(arm, motion):
    t, q, qd, qdd = motion
    inertia = np.einsum("nij,nj->ni", arm.mass_matrix(q), qdd)
    velocity = np.einsum("nij,nj->ni", arm.coriolis_matrix(q, qd), qd)
    gravity = arm.gravity_terms(q)
    tau = simulate.inverse_dynamics(arm, q, qd, qdd)
    fig = plots.plot_torque_split(t, inertia, velocity, gravity, joint_names=["shoulder", "elbow"])
    assert [ax.get_title() for ax in fig.axes] == ["shoulder", "elbow"]
    for j, ax in enumerate(fig.axes):
        lines = ax.get_lines()
        assert [line.get_label().split()[0] for line in lines] == [
            "inertia",
            "centripetal/Coriolis",
            "gravity",
            "total",
        ]
        for line, expected in zip(lines, (inertia, velocity, gravity, tau)):
            assert line.get_xdata() == pytest.approx(t)
            assert line.get_ydata() == pytest.approx(expected[:, j], abs=1e-12)
    plt.close(fig)


def test_torque_split_of_one_joint_accepts_1d_arrays():
    t = np.linspace(0.0, 1.0, 3)
    fig = plots.plot_torque_split(t, [1.0, 2.0, 3.0], [0.5, 0.5, 0.5], [-1.0, 0.0, 1.0])
    assert len(fig.axes) == 1
    assert fig.axes[0].get_lines()[-1].get_ydata() == pytest.approx([0.5, 2.5, 4.5])
    plt.close(fig)


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(velocity_terms=np.zeros((4, 2))), r"velocity_terms: expected shape \(5, n\)"),
        (dict(gravity_terms=np.zeros((5, 3))), "gravity_terms: expected 2 joint columns"),
        (dict(inertia_terms=np.full((5, 2), np.nan)), r"inertia_terms: non-finite value at t\[0\], joint 1"),
        (
            dict(gravity_terms=np.array([[0, 0]] * 4 + [[0, np.inf]])),
            r"gravity_terms: non-finite value at t\[4\], joint 2",
        ),
        (dict(t=np.zeros((5, 1))), "t: expected a 1-D array"),
        (dict(joint_names=["only one"]), "joint_names: expected 2 names"),
    ],
)
def test_torque_split_bad_input_names_the_argument(change, message):
    args = dict(
        t=np.linspace(0, 1, 5),
        inertia_terms=np.zeros((5, 2)),
        velocity_terms=np.zeros((5, 2)),
        gravity_terms=np.ones((5, 2)),
        joint_names=None,
    )
    args.update(change)
    with pytest.raises(ValueError, match=message):
        plots.plot_torque_split(**args)


def test_torque_shares_by_hand():
    # joint 1: RMS 1, 0, 3 -> 1/4, 0, 3/4; joint 2: RMS 2, 2, 0 -> 1/2, 1/2, 0
    inertia = [[1.0, 2.0], [-1.0, -2.0]]
    velocity = [[0.0, 2.0], [0.0, 2.0]]
    gravity = [[3.0, 0.0], [-3.0, 0.0]]
    shares = plots.torque_shares(inertia, velocity, gravity)
    assert shares == pytest.approx(np.array([[0.25, 0.0, 0.75], [0.5, 0.5, 0.0]]))


def test_torque_shares_rejects_mismatch_and_all_zero():
    with pytest.raises(ValueError, match="gravity_terms: expected shape"):
        plots.torque_shares(np.ones((3, 2)), np.ones((3, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError, match="all three terms are zero"):
        plots.torque_shares(np.zeros(3), np.zeros(3), np.zeros(3))


def test_energy_plot_shows_the_drift_of_the_total():
    t = np.linspace(0.0, 1.0, 4)
    kinetic, potential = np.array([0.0, 1.0, 2.0, 3.0]), np.array([5.0, 4.0, 3.5, 2.0])
    fig = plots.plot_energy(t, kinetic, potential)
    total = fig.axes[0].get_lines()[2].get_ydata()
    assert total == pytest.approx([5.0, 5.0, 5.5, 5.0])
    assert fig.axes[1].get_lines()[0].get_ydata() == pytest.approx([0.0, 0.0, 0.5, 0.0])
    plt.close(fig)
    with pytest.raises(ValueError, match="potential"):
        plots.plot_energy(t, kinetic, potential[:3])


def test_divergence_plot_distance_is_the_euclidean_gap():
    t = np.linspace(0.0, 1.0, 3)
    a = np.zeros((3, 2))
    b = np.array([[3e-6, 4e-6], [0.3, 0.4], [3.0, 4.0]])
    fig = plots.plot_divergence(t, a, b)
    assert fig.axes[-1].get_lines()[0].get_ydata() == pytest.approx([5e-6, 0.5, 5.0])
    assert fig.axes[-1].get_yscale() == "log"
    plt.close(fig)


def test_phase_portrait_plots_velocity_against_angle():
    q = np.column_stack([np.linspace(0, 1, 5), np.linspace(1, 2, 5)])
    qd = 2 * q
    fig = plots.plot_phase_portrait(q, qd, title="two joints")
    assert fig.get_suptitle() == "two joints"
    first = fig.axes[1].get_lines()[0]
    assert first.get_xdata() == pytest.approx(q[:, 1]) and first.get_ydata() == pytest.approx(qd[:, 1])
    plt.close(fig)
    with pytest.raises(ValueError, match="qd: expected shape"):
        plots.plot_phase_portrait(q, qd[:4])


def test_arm_motion_plot_shows_the_last_pose_and_the_angles():
    before = plt.get_fignums()
    view = plots.ArmMotionPlot(2, reach=2.0, duration=1.0)
    t = np.linspace(0.0, 1.0, 11)
    q = np.column_stack([t, np.pi / 2 * t])
    view.update(t, q, [1.0, 0.5])
    # at t = 1: elbow (sin 1, -cos 1), tip adds 0.5 (sin(1 + pi/2), -cos(1 + pi/2))
    tip = [np.sin(1.0) + 0.5 * np.cos(1.0), -np.cos(1.0) + 0.5 * np.sin(1.0)]
    assert view.arm.get_xydata()[-1] == pytest.approx(tip)
    assert view.path.get_xydata()[-1] == pytest.approx(tip)
    assert view.angles[1].get_ydata() == pytest.approx(q[:, 1])
    assert view._repr_png_().startswith(b"\x89PNG")
    assert plt.get_fignums() == before  # not registered with pyplot: no stray figure in notebooks
    with pytest.raises(ValueError, match=r"q: expected shape \(11, n\)"):
        view.update(t, q[:5], [1.0, 0.5])


def test_plot_arm_motion_rejects_angles_of_the_wrong_width():
    t = np.linspace(0.0, 1.0, 4)
    with pytest.raises(ValueError, match="q: expected 2 joint columns"):
        plots.plot_arm_motion(t, np.zeros((4, 3)), [1.0, 1.0])
