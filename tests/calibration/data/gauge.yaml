# the step gauge as built (docs/formats.md)
format: pickcell-gauge-1
steps:
  - {height_mm: 5, width_mm: 20}
  - {height_mm: 10, width_mm: 20}
  - {height_mm: 15, width_mm: 20}
  - {height_mm: 20, width_mm: 20}
