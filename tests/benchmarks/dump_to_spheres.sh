#!/bin/sh
# LAMMPS atom dump (columns id radius x y z, orthogonal box) -> micromacro sphere text file:
#   # box xmin xmax ymin ymax zmin zmax
#   id x y z r
# Usage: dump_to_spheres.sh dense.dump > dense.txt
awk '
  /ITEM: BOX BOUNDS/ { for (i = 0; i < 3; ++i) { getline; lo[i] = $1; hi[i] = $2 }
                       printf "# box %s %s %s %s %s %s\n", lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]; next }
  /ITEM: ATOMS/      { atoms = 1; next }
  /ITEM:/            { atoms = 0; next }
  atoms              { print $1, $3, $4, $5, $2 }
' "$1"
