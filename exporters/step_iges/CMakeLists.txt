# exporters/step_iges (being written)
