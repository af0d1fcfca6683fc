"""The report's sub-models: actuators, propulsion orders, ballast blowing and venting, plane stall."""
