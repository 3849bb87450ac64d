"""The one error type users see: a scene or option that cannot be simulated as given."""


class SceneError(ValueError):
    """Bad input. The message names the field (dotted path) and says how to fix it."""

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(f"{field}: {message}")
