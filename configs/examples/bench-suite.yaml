# `vantage bench configs/examples/bench-suite.yaml`: several bench configs in one call, each into
# a folder of its name under out/bench-suite/, with one summary of them all (bench.json, bench.csv,
# bench.html with plots of speed against problem size and of mismatch).
bench:
  suite: [bench-as1-cell.yaml, bench-ctc01.yaml]
output: {dir: out/bench-suite}
