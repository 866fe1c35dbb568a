"""Example protocol files (package data): see :mod:`elastocap.lab.examples`."""
