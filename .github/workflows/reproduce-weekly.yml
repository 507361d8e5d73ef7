name: reproduce-weekly
# The whole pipeline on the default profile, every week: publishes reports/ (the HTML report, the
# summary table, the executed notebooks), figures/ and results/ as an artifact, then fails loudly when
# a finding differs without a checked known difference, or a known difference no longer holds (python -m analysis.summary check), so drift is caught.
on:
  schedule:
    - cron: "17 3 * * 1"   # Mondays 03:17 UTC
  workflow_dispatch:
jobs:
  reproduce:
    runs-on: ubuntu-latest
    timeout-minutes: 360
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11.7"
      - name: make reproduce (default profile)
        run: make reproduce TORCH_PIP_ARGS="--index-url https://download.pytorch.org/whl/cpu"
      - name: metrics
        run: .venv/bin/dvc metrics show
      - name: summary table
        if: always()
        run: |
          if [ -f reports/summary.md ]; then cat reports/summary.md >> "$GITHUB_STEP_SUMMARY"; fi
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: study-outputs
          path: |
            reports/
            figures/
            results/
      - name: the reproduction ledger holds (fails on drift)
        run: .venv/bin/python -m analysis.summary check --require-all
