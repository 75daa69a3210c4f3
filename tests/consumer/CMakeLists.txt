# tests for consumer: see the folder's sources
