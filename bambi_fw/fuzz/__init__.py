"""Fuzzing of the MAVLink input path: the libFuzzer campaign (runner) and the
differential against pymavlink (differential). ``bambi-fw fuzz``, ``make fuzz``."""
