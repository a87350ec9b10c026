"""Section IV: model correction from past information. To be written (issue 4)."""

__all__ = ["PastInformationCorrection"]


class PastInformationCorrection:
    """Placeholder until issue 4 lands."""

    def __init__(self, *args, **kwargs):
        raise NotImplementedError("PastInformationCorrection is not written yet (issue 4)")
