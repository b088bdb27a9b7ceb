"""Recompute the reaching controllers' logged channels and tau from logged q, dq (numpy only)."""
import numpy as np, re, sys
import os
R = os.path.join(os.path.dirname(os.path.abspath(__file__)), '../../../../shared/reference/reaching/')

def arm(meta):
    base = float(re.search(r'^base_length = (.*)$', meta, re.M).group(1))
    L = [float(v) for v in re.findall(r'^length = (.*)$', meta.split('[channels]')[0], re.M)]
    return base, np.array(L)

def fk_jac(base, L, q):
    th = np.cumsum(q)
    pts = np.zeros((len(L) + 1, 2)); pts[0] = [base, 0]
    for i in range(len(L)):
        pts[i + 1] = pts[i] + L[i] * np.array([np.cos(th[i]), np.sin(th[i])])
    p = pts[-1]; d = p - pts[:-1]
    J = np.vstack([-d[:, 1], d[:, 0]])
    return p, J

def load(name):
    z = np.load(R + name + '.sklog.npz'); meta = str(z['__meta__'])
    ctrl = meta.split('[extra.source_config.controller]')[1].split('[extra.run]')[0]
    params = dict((k, float(v)) for k, v in re.findall(r'^(\w+) = ([-\d.e]+)$', ctrl, re.M))
    tgt = re.search(r'pos = \[(.*?)\]', meta).group(1)
    return z, arm(meta), params, np.array([float(v) for v in tgt.split(',')])

def torque_err(z, b, L, k, d, c, eq, kt=None):
    q, dq, tau, ep = z['q'], z['dq'], z['tau'], z['endpoint']
    e_p = e_t = 0.0
    for i in range(len(q)):
        p, J = fk_jac(b, L, q[i]); e_p = max(e_p, np.abs(p - ep[i]).max())
        ki = k if kt is None else kt[i]
        t = J.T @ (ki * (eq[i] - p) - d * (J @ dq[i])) - c * dq[i]
        e_t = max(e_t, np.abs(t - tau[i]).max())
    return e_p, e_t

def shaped(z, b, L, tgt, dt, t1, t2, ratio, variant):
    """Two cascaded first-order lags x1, x2 (= equilibrium), seeded with p0, advanced once per step."""
    q = z['q']; n = len(q)
    p0 = fk_jac(b, L, q[0])[0]
    x1 = p0.copy(); x2 = p0.copy(); out = np.zeros((n, 2)); state = {'pa': p0.copy(), 'p0': p0}
    pa_log = np.zeros((n, 2))
    for i in range(n):
        p = fk_jac(b, L, q[i])[0]
        r = ratio(p, state, pa_log, i)
        u = r * tgt + (1 - r) * p
        if variant == 'euler_then_log':
            x1 = x1 + dt / t1 * (u - x1); x2 = x2 + dt / t2 * (x1 - x2)
        elif variant == 'euler_old_x1':
            x1n = x1 + dt / t1 * (u - x1); x2 = x2 + dt / t2 * (x1 - x2); x1 = x1n
        elif variant == 'exact':
            a1 = np.exp(-dt / t1); a2 = np.exp(-dt / t2)
            x1 = a1 * x1 + (1 - a1) * u; x2 = a2 * x2 + (1 - a2) * x1
        out[i] = x2
    return out, pa_log

def shaper(P, tgt, dt, t1, t2, ratio):
    """Equilibrium per frame: updated at every frame but the last (which repeats the previous)."""
    n = len(P); x1 = P[0].copy(); x2 = P[0].copy(); out = np.zeros((n, 2)); aux = np.zeros((n, 2))
    st = {'pa': P[0].copy(), 'p0': P[0].copy()}
    for i in range(n):
        if i < n - 1:
            r = ratio(P[i], st)
            u = r * tgt + (1 - r) * P[i]
            x1 = x1 + dt / t1 * (u - x1); x2 = x2 + dt / t2 * (x1 - x2)
        out[i] = x2; aux[i] = st['pa']
    return out, aux

def pos_ratio(a, tgt):
    def f(p, st):
        d = np.linalg.norm(tgt - p) / np.linalg.norm(tgt - st['p0'])
        r = 0.5 * (np.sqrt((d - 1) ** 2 + 4 * a) - (d - 1))
        return min(max(r, 0.0), 1.0)
    return f

def adaptive_ratio(eps, T, dt, tgt, order):
    def f(p, st):
        pa = st['pa']
        den = np.linalg.norm(tgt - pa)
        if order == 'reset_ratio_drift':
            if np.linalg.norm(tgt - p) / den > 1: pa = p.copy(); den = np.linalg.norm(tgt - pa)
            r = 1 - (1 - eps) * np.linalg.norm(tgt - p) / den
            st['pa'] = pa + dt / T * (p - pa)
        return min(max(r, eps), 1.0)
    return f

if __name__ == '__main__':
    dt = 0.002
    for name in ['reach4__virtual_spring_damper', 'reach2__virtual_spring_damper__c_joint-2',
                 'reach4__time_varying_stiffness', 'reach2__time_varying_stiffness__k0-100',
                 'reach4__online_shaping', 'reach4__position_dependent_shaping',
                 'reach4__adaptive_shaping']:
        z, (b, L), Pm, tgt = load(name); g = lambda k, dflt: Pm.get(k, dflt)
        P = np.array([fk_jac(b, L, qq)[0] for qq in z['q']])
        msg = []
        if 'spring' in name:
            eq = np.tile(tgt, (len(P), 1)); kt = None; k = g('k_task', 150); d = g('d_task', 25)
        elif 'time_varying' in name:
            k0, al = g('k0', 150), g('alpha', 6); t = z['time']; eq = np.tile(tgt, (len(P), 1))
            kt = k0 * (1 - (1 + al * t + al ** 2 * t ** 2 / 2) * np.exp(-al * t)); k = None
            d = g('zeta1', 0.15) * k0
            msg.append('stiffness %.1e' % np.abs(kt - z['stiffness']).max())
        else:
            if 'online' in name: rf = lambda p, st: g('r', 0.5)
            elif 'position' in name: rf = pos_ratio(g('a', 0.01), tgt)
            else: rf = adaptive_ratio(g('epsilon', 0.01), g('t_adapt', 5.0), dt, tgt, 'reset_ratio_drift')
            eq, aux = shaper(P, tgt, dt, g('t1', 0.2), g('t2', 0.2), rf); kt = None
            k, d = g('k_task', 150), g('d_task', 25)
            if 'apparent_initial' in z.files:
                msg.append('apparent_initial %.1e' % np.abs(aux - z['apparent_initial']).max())
        msg.append('equilibrium %.1e' % np.abs(eq - z['equilibrium']).max())
        ep, et = torque_err(z, b, L, k, d, g('c_joint', 0), eq, kt)
        print('%-42s channels %s; endpoint %.1e; tau (from logged q, dq and recomputed equilibrium) %.1e; %s'
              % (name, [f for f in z.files if f != '__meta__'], ep, et, ', '.join(msg)))
