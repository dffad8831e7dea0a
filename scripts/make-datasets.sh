#!/bin/sh
# SPDX-License-Identifier: GPL-3.0-or-later
# Regenerate every shipped dataset in datasets/ (datasets/README.md lists them).
# Usage: scripts/make-datasets.sh [path/to/workspan]   (default: build/bin/workspan)
# Each line below is the exact command recorded in datasets/README.md; the test
# "demo: a shipped dataset regenerates byte for byte" runs one of them again.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
workspan=${1:-$here/build/bin/workspan}
cd "$here/datasets"
# The paper's Scenario 1: a rectangular container (master) down to a mug (slave).
"$workspan" simulate --scenario container --seed 101 --rate 100 -o container_demo.csv --truth container_truth.ply
"$workspan" simulate --scenario mug --seed 102 --rate 100 -o mug_demo.csv --truth mug_truth.ply
# Scenario 2: a wrist-only workspace to a round pot; Scenario 3: shoulder-only to the same pot.
"$workspan" simulate --scenario wrist --seed 201 --rate 100 -o wrist_demo.csv --truth wrist_truth.ply
"$workspan" simulate --scenario pot --seed 202 --rate 100 -o pot_demo.csv --truth pot_truth.ply
"$workspan" simulate --scenario shoulder --seed 301 --rate 100 -o shoulder_demo.csv --truth shoulder_truth.ply
# Figure 1: a hypertonic arm's C-shaped workspace.
"$workspan" simulate --scenario hypertonic --seed 401 --rate 100 -o hypertonic_demo.csv --truth hypertonic_truth.ply
# Figure 2: the unit sphere.
"$workspan" simulate --scenario sphere --seed 501 --rate 100 -o sphere_demo.csv --truth sphere_truth.ply
# For the outlier filters: the container with 1 % labelled spikes.
"$workspan" simulate --scenario container --seed 601 --rate 100 --outliers 0.01 -o container_outliers_demo.csv
# For map --slave-boundary: an object that is star-shaped but not convex, an L-shaped prism.
/usr/bin/python3 -c "P=[(0,0),(.3,0),(.3,.1),(.1,.1),(.1,.3),(0,.3)];n=6;V=[(x,y,0) for x,y in P]+[(x,y,.1) for x,y in P];F=[f for i in range(n) for f in ((i,(i+1)%n,n+(i+1)%n),(i,n+(i+1)%n,n+i))]+[f for t in ((0,2,1),(0,3,2),(0,5,3),(3,5,4)) for f in (t,(n+t[0],n+t[2],n+t[1]))];open('lshape_prism.off','w').write('OFF\n%d %d 0\n'%(len(V),len(F))+''.join('%g %g %g\n'%v for v in V)+''.join('3 %d %d %d\n'%f for f in F))"
