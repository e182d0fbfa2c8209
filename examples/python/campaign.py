#!/usr/bin/python3
"""A 200-run Monte Carlo campaign on a local Dask cluster (one worker per core): the spec
campaign.yaml next to this file, results (CSV, JSON, statistics, figures) in
ommpc-sweep-robustness/. Run it again and it resumes: finished runs are not redone.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/campaign.py [--workers N]

The same as `python3 -m ommpc.sweep examples/python/campaign.yaml`.
"""

import os
import sys

from ommpc import sweep

if __name__ == "__main__":
    spec = os.path.join(os.path.dirname(os.path.abspath(__file__)), "campaign.yaml")
    sys.exit(sweep.main([spec, *sys.argv[1:]]))
