# tests for cli: see the folder's sources
