"""Files: the run-file format (`runfile`); the drivers that stream runs into it are verbs
(`kirchtaylor.chaos.runs`)."""
