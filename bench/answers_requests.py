# Deterministic random plan requests for bench/answers.sh: 42 local ones (static, linear,
# turning and accelerating targets at 0.1-3 m of noise, bent paths, wind, both presets),
# 8 fleets and 4 geographic ones. `python3 bench/answers_requests.py DIR`.
import json, math, random, os, sys
out = sys.argv[1]; os.makedirs(out, exist_ok=True)
R = random.Random(20261223)
def poly(cx, cy, r, n=None):
    n = n or R.randint(3, 6); a0 = R.uniform(0, 6.28)
    return [{"x": cx + r*math.cos(a0 + 2*math.pi*i/n), "y": cy + r*math.sin(a0 + 2*math.pi*i/n)} for i in range(n)]
def track(kind, x0, y0, vx, vy, sigma, n=8, dt=1.0, omega=0.0, ax=0.0, ay=0.0):
    pts = []
    for i in range(n):
        t = -(n-1-i)*dt
        if kind == "turn":
            th = math.atan2(vy, vx) + omega*t; v = math.hypot(vx, vy)
            # integrate roughly: circle
            if abs(omega) > 1e-9:
                x = x0 + v/omega*(math.sin(th) - math.sin(math.atan2(vy, vx)))
                y = y0 - v/omega*(math.cos(th) - math.cos(math.atan2(vy, vx)))
            else: x, y = x0+vx*t, y0+vy*t
        else:
            x = x0 + vx*t + 0.5*ax*t*t; y = y0 + vy*t + 0.5*ay*t*t
        pts.append({"t": t, "x": x + R.gauss(0, sigma), "y": y + R.gauss(0, sigma)})
    return pts
def local(i):
    L = R.uniform(200, 600); kind = ["static", "linear", "turn", "accel", "bent", "wind"][i % 6]
    path = [{"x": 0, "y": 0}, {"x": L, "y": 0}]
    if kind == "bent":
        path = [{"x": 0, "y": 0}, {"x": L/3, "y": R.uniform(-80, 80)}, {"x": 2*L/3, "y": R.uniform(-80, 80)}, {"x": L, "y": 0}]
    speed = R.uniform(8, 15); sd = R.uniform(3, 10)
    obs = []
    for j in range(R.randint(1, 3)):
        cx = R.uniform(0.3, 0.7)*L; cy = R.uniform(-30, 30); r = R.uniform(8, 30)
        o = {"id": f"o{j}", "polygon": poly(0, 0, r) if kind not in ("static", "bent") else poly(cx, cy, r)}
        sigma = R.choice([0.1, 1.0, 3.0])
        if kind in ("linear", "wind"):
            vx, vy = R.uniform(-8, 8), R.uniform(-8, 8)
            o["track"] = track("lin", cx - vx*5, cy - vy*5, vx, vy, sigma); o["polygon"] = poly(0,0,r)
        elif kind == "turn":
            o["track"] = track("turn", cx, cy - 40, 0, 8, sigma, omega=R.choice([-0.1, 0.1]))
        elif kind == "accel":
            o["track"] = track("acc", cx, cy - 40, 0, 3, sigma, ax=0, ay=0.8)
        if "track" in o:
            # polygon relative to centroid: place it at the last fix
            last = o["track"][-1]; o["polygon"] = [{"x": p["x"]+last["x"], "y": p["y"]+last["y"]} for p in o["polygon"]]
            if R.random() < 0.5:
                for p in o["track"]: p["sigma"] = sigma
        obs.append(o)
    req = {"global_path": path, "obstacles": obs, "uav": {"speed": speed, "safety_distance": sd}, "planner": {"seed": R.randint(0, 10**9)}}
    if kind == "wind": req["wind"] = {"x": R.uniform(-4, 4), "y": R.uniform(-4, 4)}
    if R.random() < 0.3: req["planner"]["preset"] = "paper"
    return req
def fleet(i):
    n = R.randint(2, 6); uavs = []
    for k in range(n):
        a = R.uniform(0, 2*math.pi); r = 400
        uavs.append({"id": f"u{k}", "global_path": [{"x": r*math.cos(a), "y": r*math.sin(a)}, {"x": -r*math.cos(a)+R.uniform(-50,50), "y": -r*math.sin(a)+R.uniform(-50,50)}],
                     "uav": {"speed": R.uniform(8, 15), "safety_distance": 5}, **({"priority": R.randint(0, 3)} if R.random() < 0.5 else {})})
    obs = [{"id": "box", "polygon": poly(R.uniform(-50, 50), R.uniform(-50, 50), 20)}] if i % 2 else []
    return {"uavs": uavs, "obstacles": obs, "planner": {"seed": R.randint(0, 10**9)}}
def geo(i):
    lat0, lon0 = 47.3977, 8.5456
    d = lambda dx, dy: {"latitude_deg": lat0 + dy/111320, "longitude_deg": lon0 + dx/(111320*math.cos(math.radians(lat0)))}
    L = R.uniform(300, 600)
    req = {"global_path": [d(0, 0), d(L, R.uniform(-50, 50))], "uav": {"speed": R.uniform(8, 14), "safety_distance": 8},
           "obstacles": [{"id": "area", "polygon": [d(L/2-20, -20), d(L/2+20, -20), d(L/2+20, 20), d(L/2-20, 20)]}], "planner": {"seed": R.randint(0, 10**9)}}
    return req
for i in range(42): json.dump(local(i), open(f"{out}/local-{i:02}.json", "w"))
for i in range(8): json.dump(fleet(i), open(f"{out}/fleet-{i:02}.json", "w"))
for i in range(4): json.dump(geo(i), open(f"{out}/geo-{i:02}.json", "w"))
