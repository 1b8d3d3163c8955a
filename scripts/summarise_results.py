"""Print the Markdown table of every results.json under a folder (symnav.experiments.lanes.summary_table).

    python scripts/summarise_results.py FOLDER [--against POLICY]
"""

import argparse

from symnav.experiments.lanes import summary_table

parser = argparse.ArgumentParser()
parser.add_argument("folder")
parser.add_argument("--against", help="policy to compare every other one with, e.g. random")
args = parser.parse_args()
print(summary_table(args.folder, args.against))
