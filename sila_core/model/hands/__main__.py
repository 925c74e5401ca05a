"""`python -m sila_core.model.hands` writes every hand model's URDF from its spec."""

from sila_core.model.hands import write_urdfs

for written in write_urdfs():
    print(written)
