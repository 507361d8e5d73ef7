name: test
on:
  push:
  pull_request:
jobs:
  test:
    runs-on: ubuntu-latest
    timeout-minutes: 45
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11.7"
      - name: make check
        # ruff check, ruff format --check, notebooks stripped (installs the venv first)
        run: make check TORCH_PIP_ARGS="--index-url https://download.pytorch.org/whl/cpu"
      - name: make test
        # torch comes from the PyTorch CPU wheel index (never a CUDA build)
        run: make test TORCH_PIP_ARGS="--index-url https://download.pytorch.org/whl/cpu"
