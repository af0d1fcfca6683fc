"""The standard manoeuvres of the report: definitive, normal and emergency studies."""
