"""The authors' ball drops seen by their camera and by ours (analysis/SCENE.md).

Geometry only: a ball of radius 0.03 m falls straight down from 1.0 m above the floor at
points of the drop regions (a 13 x 13 grid), ignoring the arm and the torso it may hit. For
each camera: the share of drops that cross the view, how long a crossing lasts, the ball's
largest apparent diameter, and the share of drops that land in view.
  /usr/bin/python3 analysis/scene_map.py
The authors' left eye: the iCub's DH chain (icub-tech-iit documentation, "iCub Forward
Kinematics - Head") with neck pitch -25 deg, yaw 40 deg, eyes at 0, on a root 0.5976 m above
the floor: 0.075 m forward, 0.061 m left, 0.919 m up, looking 42.8 deg left and 18.9 deg down.
Ours: src/sim/layout.hpp (kEye, kHeadYawDeg, kHeadPitchDeg).
"""
import numpy as np
d2r=np.pi/180
def cam(eye, az, el, fovy=50, W=320, H=240):
    z=np.array([np.cos(el*d2r)*np.cos(az*d2r), np.cos(el*d2r)*np.sin(az*d2r), np.sin(el*d2r)])
    x=np.cross(z,[0,0,1]); x/=np.linalg.norm(x); y=np.cross(z,x)
    f=0.5*H/np.tan(0.5*fovy*d2r)
    return dict(eye=np.array(eye),R=np.stack([x,y,z],1),f=f,W=W,H=H)
def project(c,p):
    q=c['R'].T@(np.asarray(p)-c['eye'])
    if q[2]<=0.01: return None
    return c['f']*q[0]/q[2]+c['W']/2, c['f']*q[1]/q[2]+c['H']/2, q[2]
def inview(c,p,r=0.03):
    pr=project(c,p)
    if pr is None: return False
    u,v,d=pr; rp=c['f']*r/d
    return -rp<u<c['W']+rp and -rp<v<c['H']+rp
ours=cam([0.02,0.05,0.98],52,-42)
authors=cam([0.075,0.061,0.919],42.8,-18.9)
def fall(c, x, y, h=1.0, r=0.03, hz=5.0):
    zs=np.linspace(h, r, 400)
    vis=[inview(c,[x,y,z],r) for z in zs]
    t=np.sqrt(2*(h-zs)/9.81)
    tin=t[np.array(vis)]
    dur=(tin.max()-tin.min()) if len(tin) else 0.0
    size=max((2*c['f']*r/project(c,[x,y,z])[2] for z,v in zip(zs,vis) if v), default=0)
    return dur, inview(c,[x,y,r],r), size
for name,c in [('authors',authors),('ours',ours)]:
  for reg,(a,b) in [('DS2',(0,0.3)),('DS3',(0.1,0.4))]:
    g=np.linspace(a,b,13)
    res=[fall(c,x,y) for x in g for y in g]
    dur=np.array([r[0] for r in res]); land=np.array([r[1] for r in res]); size=np.array([r[2] for r in res])
    print(f"{name:8s} {reg}: crosses view {np.mean(dur>0)*100:5.1f}% of drops, in view {dur[dur>0].mean():.3f} s (frames at 5 Hz: {dur[dur>0].mean()*5:.2f}), largest {np.median(size[size>0]):.0f} px median; lands in view {land.mean()*100:5.1f}%")
