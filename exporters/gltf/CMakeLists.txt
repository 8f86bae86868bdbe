# exporters/gltf (being written)
