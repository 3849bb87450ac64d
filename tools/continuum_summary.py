"""Print the e∞ table of a finished report as Markdown (for docs/validation.md).

    python tools/continuum_summary.py fem-impact-report/report.json
"""

import json
import sys


def main(path):
    report = json.load(open(path))
    print(f"From `{report['command']}` (fem-impact {report['versions']['fem-impact']}).\n")
    for kind, table in report["continuum"].items():
        print(f"| {kind} route | e∞ | ± error estimate |")
        print("|---|---|---|")
        for row in table["rows"]:
            print(f"| {row['route']} ({row['detail']}) | {row['e_inf']:.9f} | {row['error_estimate']:.1e} |")
        verdict = "yes" if table["agree"] else "no"
        print(f"\nSpread {table['spread']:.1e}; all pairs within their combined estimates: {verdict}; "
              f"within {table['floor']:g}: {'yes' if table['within_floor'] else 'no'}.\n")
    for a in report["attachment_agreement"]:
        print(f"- {a['a']} vs {a['b']}: |Δe∞| = {a['difference']:.1e}, combined estimate "
              f"{a['combined_error']:.1e}: {'agree' if a['agree'] else 'differ'}.")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tools/continuum_summary.py REPORT.json  (the report.json of a "
                 "finished `fem-impact report`, e.g. fem-impact-report/report.json)")
    main(sys.argv[1])
