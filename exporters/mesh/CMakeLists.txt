# exporters/mesh (being written)
