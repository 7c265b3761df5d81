"""SALib's own indices of a rollsweep sampled dataset: reads the design from
manifest.json and each metric of sensitivity.parquet from the dataset's table in index
order (a search not reached in range at the range's upper bound, as rollsweep takes it),
runs SALib.analyze.sobol or .morris, and prints both sides as JSON."""
import json
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from SALib.analyze import morris, sobol

d = Path(sys.argv[1])
m = json.loads((d / "manifest.json").read_text())
sample, study = m["resolved"]["sample"], m["resolved"]["study"]
design = sample["design"]
names = [p["param"] for p in sample["params"]]
bounds = [[p["lo"], p["hi"]] for p in sample["params"]]
problem = {"num_vars": len(names), "names": names, "bounds": bounds}
table = pq.read_table(d / f"{m['table']}.parquet").sort_by("index")
ours = pq.read_table(d / "sensitivity.parquet").to_pylist()

out = {}
for metric in dict.fromkeys(r["metric"] for r in ours):
    if metric == "value":
        column = "threshold_" + study["axis"].replace(".", "_")
        hi = study["search"]["hi"]
        y = [hi if s == "not_reached" else v for v, s in zip(table[column].to_pylist(), table["status"].to_pylist())]
    else:
        y = table[metric].to_pylist()
    y = np.array(y, dtype=float)
    mine = [r for r in ours if r["metric"] == metric]
    if design["method"] == "saltelli":
        second = design["second_order"]
        si = sobol.analyze(problem, y, calc_second_order=second, num_resamples=1000, seed=1)
        res = {"S1": list(si["S1"]), "ST": list(si["ST"]), "S1_conf": list(si["S1_conf"]), "ST_conf": list(si["ST_conf"])}
        if second:
            s2 = si["S2"]
            res["S2"] = [[None if np.isnan(s2[j][k]) else s2[j][k] for k in range(len(names))] for j in range(len(names))]
        out[metric] = {
            "salib": res,
            "ours": {
                "S1": [r["s1"] for r in mine if r["parameter_2"] is None],
                "ST": [r["st"] for r in mine if r["parameter_2"] is None],
                "S1_conf": [r["s1_conf"] for r in mine if r["parameter_2"] is None],
                "ST_conf": [r["st_conf"] for r in mine if r["parameter_2"] is None],
                "S2": [[names.index(r["parameter"]), names.index(r["parameter_2"]), r["s2"]] for r in mine if r["parameter_2"] is not None],
            },
        }
    else:
        x = np.column_stack([table[n.replace(".", "_")].to_numpy() for n in names]).astype(float)
        si = morris.analyze(problem, x, y, num_resamples=1000, num_levels=design["levels"], seed=1)
        out[metric] = {
            "salib": {k: list(si[k]) for k in ("mu_star", "sigma", "mu", "mu_star_conf")},
            "ours": {k: [r[k] for r in mine] for k in ("mu_star", "sigma", "mu", "mu_star_conf")},
        }
print(json.dumps(out))
