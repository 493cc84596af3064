"""dynlib's chain algorithms against Pinocchio (rnea, crba) on random chains and on the published arms.

The Pinocchio model is made by :func:`dynlib.crosscheck.pinocchio_model`; its frames are checked
against the chain's own ``T_i`` first, so the dynamics comparison is between like models.
"""

import numpy as np
import pytest

from dynlib import kinematics, newton_euler, random_arms, robots, trace_form
from dynlib.crosscheck import pinocchio_model, split_at_joint

pin = pytest.importorskip("pinocchio")


ARMS = {
    "random RPRRR": lambda: random_arms.random_arm(5, seed=0, prismatic=(2,)),
    "random RRRRRR": lambda: random_arms.random_arm(6, seed=1),
    "random PRRPRRR": lambda: random_arms.random_arm(7, seed=7, prismatic=(0, 3)),
    "PUMA 560": robots.puma560,
    "Stanford arm": robots.stanford_arm,
}


@pytest.mark.parametrize("name", ARMS)
def test_rnea_and_crba_match_pinocchio(name, random_states):
    chain = ARMS[name]()
    model = pinocchio_model(chain)
    data = model.createData()
    q, qd, qdd = random_states(21, chain.n, N=6)
    ours_tau = {
        "rnea": newton_euler.inverse_dynamics(chain, q, qd, qdd),
        "trace": trace_form.inverse_dynamics(chain, q, qd, qdd),
    }
    ours_M = newton_euler.mass_matrix(chain, q)
    for k in range(len(q)):
        tau = pin.rnea(model, data, q[k], qd[k], qdd[k])
        M = pin.crba(model, data, q[k])
        M = np.triu(M) + np.triu(M, 1).T
        scale = max(1.0, np.max(np.abs(tau)))
        for method, values in ours_tau.items():
            assert np.max(np.abs(values[k] - tau)) < 1e-10 * scale, method
        assert np.max(np.abs(ours_M[k] - M)) < 1e-10 * max(1.0, np.max(np.abs(M)))


def test_frames_match_pinocchio_forward_kinematics(random_chain, random_states):
    chain = random_chain(3, 5, (1,))
    model = pinocchio_model(chain)
    data = model.createData()
    q = random_states(5, chain.n, N=1)[0][0]
    pin.forwardKinematics(model, data, q)
    T = kinematics.frame_transforms(chain, q)
    for i in range(1, chain.n + 1):
        _, post = split_at_joint(chain.numeric_parameters[0], i - 1)
        frame = data.oMi[i] * post
        assert np.allclose(frame.homogeneous, T[i], atol=1e-12)
