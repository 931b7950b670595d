"""A scripted ground station (pymavlink): sends the mission trigger and watches the mission."""

from bambi_fw.gcs.station import GcsResult, TriggerParams, run_ground_station

__all__ = ["GcsResult", "TriggerParams", "run_ground_station"]
