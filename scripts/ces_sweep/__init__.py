"""ces-sweep's parts (docs/sweeps.md); scripts/ces-sweep is the command and runs cli.run.

The parts, each depending only on those above it:
  common    bad input, messages, atomic files
  settings  defaults < sweep file < flags, checked; where the programs are
  plan      the grid's units (trainings, cells), their folders and specs, which have finished
  bar       the bar, and the points a row misses
  cell      running one unit's programs to its result.json or failed.json
  local     the local backend (a pool of workers) and the progress bar
  slurm     the Slurm backend (job arrays) and its array tasks
  summary   summary.md and summary.png from the summary
  gather    the summary of what a sweep's folder holds; compare's difference
  cli       the command line and its exit statuses
"""
