# found by tests/fuzz (seed 1, mutant 8956): a parser message quoting a control character
name: "satellite\"
base:
  mass: 200
