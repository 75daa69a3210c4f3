# tests for sph: see the folder's sources
