"""The paper's equivalent spring-mass lattice, its Bloch dispersion and complex bands, the
band gaps, and the gaps, poles and gap maps of finite chains."""

__all__: list[str] = []
