//! Gmsh MSH 4.1 import and export. (Being built: see issue 2.)
