"""One-off (session 9): the tables of README.md from snapshots_seed*.json (ema_eval.py's results).
    python3 ema_analyse.py snapshots_seed0.json snapshots_seed1.json"""
import json
import statistics
import sys

VARIANTS = ["target", "ema1e-3", "ema2e-4"]
for path in sys.argv[1:]:
    results = json.load(open(path))
    table = {}
    for name, entry in results.items():  # "<updates>_<variant>.pt"
        table.setdefault(int(name[:7]), {})[name[8:-3]] = entry
    updates = sorted(table)  # one snapshot every 10,000 environment steps, from 50,000
    print(f"{path}: success on the validation's / the evaluation's targets")
    print("env steps  " + "  ".join(f"{v:>13}" for v in VARIANTS))
    for position, u in enumerate(updates, start=5):
        print(f"{position * 10000:9d}  " + "  ".join(f"{table[u][v]['val']:.2f} / {table[u][v]['eval']:.2f}"
                                                   for v in VARIANTS))
    for v in VARIANTS:
        late = [table[u][v] for position, u in enumerate(updates, start=5) if position >= 8]
        # train.launch's validations: every 20,000 steps and at the end; the best (the later of equals) is actor.pt
        candidates = [(position, table[u][v]) for position, u in enumerate(updates, start=5)
                      if position % 2 == 0 or u == updates[-1]]
        position, chosen = max(candidates, key=lambda item: (item[1]["val"], item[0]))
        print(f"  {v:8s} mean from 80k: validation {statistics.mean(e['val'] for e in late):.3f}, evaluation "
              f"{statistics.mean(e['eval'] for e in late):.3f}; chosen as train.launch would: {position * 10000} "
              f"steps, validation {chosen['val']:.2f}, evaluation {chosen['eval']:.2f}")
