"""Results of evorec.recognize and evorec.detect: the CLI's result JSON with numpy poses."""

import numpy as np


class Detection:
    """One detection or candidate: every field of its JSON object as an attribute (``model``,
    ``score``, ``fitness``, ``inlier_fraction``, ``rmse``, ...), with ``R`` (3, 3), ``t`` (3,)
    and ``T`` (4, 4) as numpy arrays (p_scene = R p_model + t, metres)."""

    def __init__(self, fields):
        self.fields = fields
        self.R = np.array(fields["R"], dtype=np.float64).reshape(3, 3)
        self.t = np.array(fields["t"], dtype=np.float64)
        self.T = np.array(fields["T"], dtype=np.float64).reshape(4, 4)

    def __getattr__(self, name):
        try:
            return self.__dict__["fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __repr__(self):
        return f"<evorec.Detection {self.model} score {self.score:.3f}>"


class Result:
    """A run's result: ``json`` is the dict ``evorec recognize|detect --json`` writes; its
    top-level fields are attributes (``status``, ``seed``, ``method``, ``backend``,
    ``timing_ms``, ``input``, ``search``, ``warnings``, ...), and ``detections`` and
    ``candidates`` are lists of Detection. For recognize, ``detections[0]`` is the recognized
    object. ``json_text`` is the JSON as the CLI writes it."""

    def __init__(self, json, json_text=None):
        self.json = json
        self.json_text = json_text
        self.detections = [Detection(d) for d in json["detections"]]
        self.candidates = [Detection(c) for c in json["candidates"]]

    def __getattr__(self, name):
        try:
            return self.__dict__["json"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __repr__(self):
        names = ", ".join(d.model for d in self.detections)
        return f"<evorec.Result {self.command} {self.status}: [{names}]>"
