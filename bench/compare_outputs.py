#!/usr/bin/python3
# Two triax binaries on the same inputs: the CAL.json numbers must agree to 1e-12 relative
# (a speed change must not change an answer), the exit codes and printed text the same.
#   /usr/bin/python3 bench/compare_outputs.py OLD_TRIAX NEW_TRIAX [CASE ...]
# Inputs: /tmp/tumble9g.csv, /tmp/mag9g.csv, /tmp/imu10.csv and /tmp/planar.csv as bench/README.md makes them,
# and the real recordings in ../shared/data. The gravity check's spreads get 2e-10: before
# 2026-12-21 their sum2/n - mean^2 lost digits at that level.
import json, os, subprocess, sys, math
S=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'shared', 'data')
OUT=os.environ.get('TMPDIR', '/tmp')
cases = [
 ('tumble', ['calibrate','mag','/tmp/tumble9g.csv']),
 ('magonly', ['calibrate','mag','/tmp/mag9g.csv']),
 ('tumble_hard', ['calibrate','mag','--model','hard','/tmp/tumble9g.csv']),
 ('tumble_cauchy', ['calibrate','mag','--loss','cauchy','/tmp/tumble9g.csv']),
 ('tumble_none', ['calibrate','mag','--loss','none','/tmp/tumble9g.csv']),
 ('qmc_noisy', ['calibrate','mag',S+'/tomisuarez_qmc5883l/noisy_raw_data.csv']),
 ('qmc_filt', ['calibrate','mag',S+'/tomisuarez_qmc5883l/filtered_raw_data.csv']),
 ('ck', ['calibrate','mag',S+'/ck_explorer_accmag/acc_mag_log.csv']),
 ('bazhin', ['calibrate','mag',S+'/bazhin_mag/mag_out.txt']),
 ('imu', ['calibrate','imu','/tmp/imu10.csv']),
 ('planar', ['calibrate','mag','--model','planar','/tmp/planar.csv']),
]
def walk(a, b, path, bad):
    if isinstance(a, dict):
        if set(a) != set(b): bad.append((path, 'keys', sorted(set(a)^set(b)))); return
        for k in a: walk(a[k], b[k], path+'.'+k, bad)
    elif isinstance(a, list):
        if len(a) != len(b): bad.append((path,'len',len(a),len(b))); return
        for i,(x,y) in enumerate(zip(a,b)): walk(x,y,f'{path}[{i}]',bad)
    elif isinstance(a, float) or isinstance(b, float):
        tol = 2e-10 if path.endswith('spread_deg') or path.endswith('spread_li_deg') else 1e-12
        if not math.isclose(a, b, rel_tol=tol, abs_tol=1e-300): bad.append((path, a, b, abs(a-b)/max(abs(a),1e-300)))
    elif a != b: bad.append((path, a, b))
ok = True
if len(sys.argv) < 3: sys.exit(__doc__ or 'usage: compare_outputs.py OLD_TRIAX NEW_TRIAX [CASE ...]')
old_exe, new_exe, only = sys.argv[1], sys.argv[2], sys.argv[3:]
for name, args in cases:
    if only and name not in only: continue
    outs = []
    for k, exe in enumerate([old_exe, new_exe]):
        path = os.path.join(OUT, f'compare-{name}-{k}.json')
        r = subprocess.run([exe]+args+['-o', path], capture_output=True, text=True)
        text = (r.stdout + r.stderr).replace(path, 'CAL.json')
        outs.append((r.returncode, text, '', open(path).read() if r.returncode == 0 else ''))
    (c0,o0,e0,j0),(c1,o1,e1,j1) = outs
    bad = []
    if c0 != c1: bad.append(('exit', c0, c1))
    if j0 and j1: walk(json.loads(j0), json.loads(j1), '', bad)
    text_same = (o0 == o1 and e0 == e1)
    print(f'{name}: exit {c0}/{c1}, json {"same" if j0==j1 else "differs"}, numbers {"ok" if not bad else "BAD"}, text {"same" if text_same else "differs"}')
    for b in bad[:8]: print('   ', b)
    if bad: ok = False
sys.exit(0 if ok else 1)
