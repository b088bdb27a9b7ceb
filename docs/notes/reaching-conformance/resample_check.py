"""Which q̇_r, q̈_r did the reference use? Invert the 2-link computed-torque law from the logged tau."""
import numpy as np
exec(open(__file__.replace('resample_check', 'filters_check')).read().split("if __name__")[0])

def spline_M(t, y, bc):
    n = len(t) - 1; h = np.diff(t); A = np.zeros((n + 1, n + 1)); r = np.zeros(n + 1)
    for i in range(1, n):
        A[i, i - 1] = h[i - 1]; A[i, i] = 2 * (h[i - 1] + h[i]); A[i, i + 1] = h[i]
        r[i] = 6 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    if bc == 'natural':
        A[0, 0] = A[n, n] = 1
    else:  # not-a-knot: M''' continuous at t1 and t_{n-1}
        A[0, 0], A[0, 1], A[0, 2] = -1 / h[0], 1 / h[0] + 1 / h[1], -1 / h[1]
        A[n, n - 2], A[n, n - 1], A[n, n] = -1 / h[n - 2], 1 / h[n - 2] + 1 / h[n - 1], -1 / h[n - 1]
    return np.linalg.solve(A, r)

def spline_nodes(t, y, bc):
    M = spline_M(t, y, bc); h = np.diff(t); n = len(t) - 1
    d = np.empty(n + 1)
    d[:-1] = (y[1:] - y[:-1]) / h - h * (2 * M[:-1] + M[1:]) / 6
    d[-1] = (y[-1] - y[-2]) / h[-1] + h[-1] * (M[-2] + 2 * M[-1]) / 6
    return d, M

def bary_nodes(t, y):
    """First and second derivative of the interpolating polynomial at its nodes (differentiation matrix)."""
    n = len(t); w = np.array([1 / np.prod([t[j] - t[k] for k in range(n) if k != j]) for j in range(n)])
    D = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            if i != j: D[i, j] = (w[j] / w[i]) / (t[i] - t[j])
        D[i, i] = -D[i].sum()
    return D @ y, D @ (D @ y)

def residual(log, dqr, ddqr, kp=200.0, kd=30.0):
    m1, I1, r1, l1, m2, I2, r2 = 1.0, 0.1, 0.5, 1.0, 0.8, 0.05, 0.4
    tg = log['time']; q, dq, tau, qref = log['q'], log['dq'], log['tau'], log['q_ref']
    worst = 0.0
    for i in range(len(tg)):
        c2, s2 = np.cos(q[i, 1]), np.sin(q[i, 1])
        H = np.array([[I1 + m1 * r1 ** 2 + I2 + m2 * (l1 ** 2 + r2 ** 2 + 2 * l1 * r2 * c2), I2 + m2 * (r2 ** 2 + l1 * r2 * c2)],
                      [I2 + m2 * (r2 ** 2 + l1 * r2 * c2), I2 + m2 * r2 ** 2]])
        h = m2 * l1 * r2 * s2; b = np.array([-h * (2 * dq[i, 0] * dq[i, 1] + dq[i, 1] ** 2), h * dq[i, 0] ** 2])
        dr = np.array([np.interp(tg[i], T, dqr[:, j]) for j in range(2)])
        ar = np.array([np.interp(tg[i], T, ddqr[:, j]) for j in range(2)])
        v = ar + kd * (dr - dq[i]) + kp * (qref[i] - q[i])
        worst = max(worst, np.abs(H @ v + b - tau[i]).max())
    return worst

if __name__ == '__main__':
    spec = dict(cutoff_hz=5.0)
    log = np.load(R + 'joint_track__lowpass.sklog.npz')
    S = np.column_stack([smooth('lowpass', Q[:, j], dtr, **spec) for j in range(2)])
    for bc in ['not-a-knot', 'natural']:
        d = np.column_stack([spline_nodes(T, S[:, j], bc)[0] for j in range(2)])
        a = np.column_stack([spline_nodes(T, S[:, j], bc)[1] for j in range(2)])
        print('lowpass, %s spline derivatives at the recording times, linear between: tau residual %.2e' % (bc, residual(log, d, a)))
    g1 = np.gradient(S, T, axis=0); print('lowpass, numpy.gradient: tau residual %.2e' % residual(log, g1, np.gradient(g1, T, axis=0)))
    # task space, Lagrange: tip derivatives at the recording times -> joint rates by the Jacobian
    log = np.load(R + 'task_track__lagrange.sklog.npz'); tip = rec['tip']
    dp = np.column_stack([bary_nodes(T, tip[:, j])[0] for j in range(2)])
    ddp = np.column_stack([bary_nodes(T, tip[:, j])[1] for j in range(2)])
    qn = log['q_ref'][::10]; l1, l2 = 1.0, 0.8
    dqr = np.zeros_like(qn); ddqr = np.zeros_like(qn)
    for i, (a, b) in enumerate(qn):
        J = np.array([[-l1 * np.sin(a) - l2 * np.sin(a + b), -l2 * np.sin(a + b)],
                      [l1 * np.cos(a) + l2 * np.cos(a + b), l2 * np.cos(a + b)]])
        dqr[i] = np.linalg.solve(J, dp[i]); w1, w12 = dqr[i, 0], dqr[i].sum()
        Jd_dq = np.array([-l1 * np.cos(a) * w1 ** 2 - l2 * np.cos(a + b) * w12 ** 2,
                          -l1 * np.sin(a) * w1 ** 2 - l2 * np.sin(a + b) * w12 ** 2])
        ddqr[i] = np.linalg.solve(J, ddp[i] - Jd_dq)
    print('lagrange: max |dp| at nodes %.3g; tau residual with barycentric derivatives at the nodes %.2e'
          % (np.abs(dp).max(), residual(log, dqr, ddqr)))
