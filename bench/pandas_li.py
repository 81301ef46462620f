#!/usr/bin/python3
"""The pandas side of `triax calibrate mag`: read_csv of the magnetometer's three columns
(usecols, the C parser), then numpy_li.py's Li & Griffiths fit. Run with Debian's
/usr/bin/python3, python3-numpy and python3-pandas:
  farm-bench --vs '/usr/bin/python3 bench/pandas_li.py FILE' -- build/triax calibrate mag FILE -o /tmp/c.json
"""
import os
import sys

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numpy_li import li_fit  # noqa: E402


def main():
    data = pd.read_csv(sys.argv[1], usecols=["mx", "my", "mz"]).to_numpy()
    centre, metric = li_fit(data)
    print("b =", centre)


if __name__ == "__main__":
    main()
