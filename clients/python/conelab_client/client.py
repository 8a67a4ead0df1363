"""The RigClient: submit, watch, wait for and read campaigns on a conelab rig server."""

import os
import uuid

import grpc
from google.protobuf import json_format

from conelab.v1 import campaign_pb2, lab_service_pb2, lab_service_pb2_grpc, rig_service_pb2, rig_service_pb2_grpc

from . import traces

_STATE_PREFIX = "CAMPAIGN_STATE_"
_ENDED = {"finished", "cancelled", "failed", "interrupted"}


class RigError(Exception):
    """A call the rig server refused or could not answer: .code is the gRPC status code name
    (e.g. "INVALID_ARGUMENT"), str() is the server's message naming the field."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def _state(value):
    return rig_service_pb2.CampaignState.Name(value)[len(_STATE_PREFIX):].lower()


def _campaign(c):
    return {
        "campaign_id": c.campaign_id, "rig_id": c.rig_id, "name": c.name,
        "state": _state(c.state), "runs_done": c.runs_done, "runs_total": c.runs_total,
        "submitted_unix_s": c.submitted_unix_s, "started_unix_s": c.started_unix_s,
        "finished_unix_s": c.finished_unix_s, "message": c.message,
        "request_id": c.request_id, "priority": c.priority, "submitter": c.submitter,
        "device_serial": c.device_serial,
    }


_STAT_KEYS = ["freq_hz", "platform_amplitude_deg", "sensor_amplitude_deg", "sensitivity_db",
              "phase_deg", "relative_drift_pct_s", "residual_rms_deg", "sensitivity_db_std",
              "platform_amplitude_deg_std", "sensor_amplitude_deg_std", "phase_deg_std",
              "relative_drift_pct_s_std", "tracking_gain", "replicates",
              "sensitivity_u_db", "phase_u_deg", "relative_drift_u_pct_s", "tilt_offset_deg",
              "tilt_offset_u_deg"]
_BUDGET_KEYS = ["combined", "expanded", "fit", "pose", "time_skew", "type_a", "dof",
                "coverage_factor"]


def _uncertainty(u):
    return {k: getattr(u, k) for k in _BUDGET_KEYS}


def _axis(s):
    """One axis's statistics: the values, their standard uncertainties (k = 1), the drift's
    interval (value -+ U, k = 2) and the budgets, as `conelab campaign results --json` prints."""
    out = {k: getattr(s, k) for k in _STAT_KEYS}
    u = s.uncertainty
    drift_u = u.relative_drift_pct_s.expanded
    out["relative_drift_interval_pct_s"] = [s.relative_drift_pct_s - drift_u,
                                            s.relative_drift_pct_s + drift_u]
    out["uncertainty"] = {name: _uncertainty(getattr(u, name)) for name in
                          ("sensitivity_db", "phase_deg", "relative_drift_pct_s",
                           "tilt_offset_deg")}
    return out


def _point(p):
    out = {"motion": p.motion, "freq_hz": p.freq_hz, "freq_x_hz": p.freq_x_hz,
           "freq_y_hz": p.freq_y_hz, "cone_angle_deg": p.cone_angle_deg,
           "point_index": p.point_index, "settle_s": p.settle_s, "window_s": p.window_s,
           "filter_time_constant_s": p.filter_time_constant_s,
           "axes": {s.axis: _axis(s) for s in p.stats}}
    if p.motion == "attitude":
        out["deflection_deg"] = [p.deflection.phi_deg, p.deflection.theta_deg,
                                 p.deflection.psi_deg]
    if p.swing_axis:
        out["axis"] = p.swing_axis
    if p.reversed:
        out["reversed"] = True
    if p.rig_id:
        out["rig_id"] = p.rig_id
    return out


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def _fill_submission(request, preset, spec, freqs, pacing):
    """The campaign of a rig's or a lab's submission: a preset name or a spec (a dict in the
    campaign file's JSON form, or a conelab.v1.CampaignSpec), the frequency filter, the pacing."""
    if preset is not None:
        request.preset = preset
    elif isinstance(spec, campaign_pb2.CampaignSpec):
        request.spec.CopyFrom(spec)
    else:
        try:
            json_format.ParseDict(spec, request.spec)
        except json_format.ParseError as e:  # a spec the wire cannot carry: bad input
            raise RigError("INVALID_ARGUMENT", f"spec: {e}") from None
    if freqs:
        request.freqs_hz.extend(float(f) for f in freqs)
    if pacing is not None:
        request.pacing = {"realtime": campaign_pb2.PACING_REALTIME,
                          "fast": campaign_pb2.PACING_FAST}[pacing]


def _connect(target, token, ca_file, cert_file, key_file, own_connection):
    """A channel to a conelab server and the call metadata carrying its token."""
    if token is None:
        token_file = os.environ.get("CONELAB_TOKEN_FILE")
        token = (_read(token_file).decode().strip() if token_file
                 else os.environ.get("CONELAB_TOKEN", "").strip())
    metadata = (("authorization", "Bearer " + token),) if token else ()
    ca_file = ca_file or os.environ.get("CONELAB_CA")
    options = [("grpc.max_receive_message_length", 64 << 20),
               ("grpc.keepalive_time_ms", 30000), ("grpc.keepalive_timeout_ms", 10000),
               ("grpc.keepalive_permit_without_calls", 1)]
    if own_connection:
        options.append(("grpc.use_local_subchannel_pool", 1))
    if (cert_file is None) != (key_file is None):
        raise ValueError("a client certificate needs both cert_file and key_file")
    if ca_file:
        credentials = grpc.ssl_channel_credentials(
            root_certificates=_read(ca_file),
            private_key=_read(key_file) if key_file else None,
            certificate_chain=_read(cert_file) if cert_file else None)
        return grpc.secure_channel(target, credentials, options=options), metadata
    if cert_file:
        raise ValueError("a client certificate is for TLS: give the server's CA as ca_file")
    return grpc.insecure_channel(target, options=options), metadata


class _Connected:
    """A client's channel: close() or use it as a context manager."""

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class RigClient(_Connected):
    """A connection to one rig server. target: "HOST:PORT". timeout_s: deadline of unary calls
    (default 30 s, and 90 s for submit, which the server answers only once it has checked the
    whole plan, for up to its 60 s plan budget; a timeout_s given applies to every call).

    token: the bearer token (default $CONELAB_TOKEN, or the file $CONELAB_TOKEN_FILE names).
    ca_file: PEM CA of the server's certificate; given, the channel uses TLS (default
    $CONELAB_CA). cert_file / key_file: a client certificate for mutual TLS. own_connection:
    a TCP connection of its own (gRPC shares one between channels to the same target by
    default; the server counts watch streams per connection when it has no tokens)."""

    def __init__(self, target="127.0.0.1:50051", timeout_s=None, token=None, ca_file=None,
                 cert_file=None, key_file=None, own_connection=False):
        self.target = target
        self.timeout_s = 30.0 if timeout_s is None else timeout_s
        self.submit_timeout_s = 90.0 if timeout_s is None else timeout_s
        self._channel, self._metadata = _connect(target, token, ca_file, cert_file, key_file,
                                                 own_connection)
        self._stub = rig_service_pb2_grpc.RigServiceStub(self._channel)

    def _call(self, method, request, timeout=True):
        if timeout is True:
            timeout = self.timeout_s
        try:
            return method(request, timeout=timeout or None, metadata=self._metadata)
        except grpc.RpcError as e:
            raise RigError(e.code().name, e.details()) from None

    def info(self):
        """The rig: id, version, limits, envelope, device profiles, presets, queue (a dict)."""
        info = self._call(self._stub.GetRigInfo, rig_service_pb2.GetRigInfoRequest())
        return json_format.MessageToDict(info, preserving_proto_field_name=True)

    def whoami(self):
        """{"name": ..., "role": "viewer" | "operator" | "admin"}: who this client is to the server."""
        who = self._call(self._stub.WhoAmI, rig_service_pb2.WhoAmIRequest())
        return {"name": who.name, "role": who.role}

    def reset_faults(self):
        """Clears a latched fault (the watchdog stopped a run); returns the rig's info."""
        info = self._call(self._stub.ResetFaults, rig_service_pb2.ResetFaultsRequest())
        return json_format.MessageToDict(info, preserving_proto_field_name=True)

    def submit(self, preset=None, spec=None, replicates=0, freqs=None, device="", pacing=None,
               priority=0, request_id=None):
        """Queues a campaign and returns its id. Give a preset name or a spec (a dict in the
        campaign file's JSON form, or a conelab.v1.CampaignSpec). request_id makes a retry safe:
        resubmitting it returns the same campaign (a fresh one is generated by default)."""
        if (preset is None) == (spec is None):
            raise ValueError("give exactly one of preset= and spec=")
        request = rig_service_pb2.SubmitCampaignRequest(
            replicates=replicates, device=device, priority=priority,
            request_id=request_id if request_id is not None else uuid.uuid4().hex)
        _fill_submission(request, preset, spec, freqs, pacing)
        return self._call(self._stub.SubmitCampaign, request,
                          timeout=self.submit_timeout_s).campaign_id

    def get(self, campaign_id):
        return _campaign(self._call(self._stub.GetCampaign,
                                    rig_service_pb2.GetCampaignRequest(campaign_id=campaign_id)))

    def list(self, state=None, page_size=50, submitter="", device="", device_serial="",
             submitted_after_unix_s=0.0, submitted_before_unix_s=0.0):
        """The newest campaigns first, filtered by state, submitter, device profile and serial
        and submission time ([after, before), seconds since 1970; 0: unbounded)."""
        request = rig_service_pb2.ListCampaignsRequest(
            page_size=page_size, submitter=submitter, device=device, device_serial=device_serial,
            submitted_after_unix_s=submitted_after_unix_s, submitted_before_unix_s=submitted_before_unix_s)
        if state:
            request.states.append(rig_service_pb2.CampaignState.Value(_STATE_PREFIX + state.upper()))
        return [_campaign(c) for c in self._call(self._stub.ListCampaigns, request).campaigns]

    def cancel(self, campaign_id):
        return _campaign(self._call(self._stub.CancelCampaign,
                                    rig_service_pb2.CancelCampaignRequest(campaign_id=campaign_id)))

    def watch(self, campaign_id):
        """Yields progress events (dicts with "kind", "runs_done", "runs_total", ...) until the
        campaign ends; the last one has kind "campaign_finished" and the campaign's "state"."""
        stream = self._stub.WatchCampaign(
            rig_service_pb2.WatchCampaignRequest(campaign_id=campaign_id), metadata=self._metadata)
        try:
            for e in stream:
                event = {"runs_done": e.runs_done, "runs_total": e.runs_total,
                         "stamp_unix_s": e.stamp_unix_s, "kind": e.WhichOneof("event")}
                if e.HasField("point_started"):
                    event.update(point_index=e.point_started.point_index,
                                 replicate=e.point_started.replicate)
                elif e.HasField("point_finished"):
                    event.update(point_index=e.point_finished.point_index,
                                 replicate=e.point_finished.replicate,
                                 axes={a.axis: json_format.MessageToDict(
                                     a, preserving_proto_field_name=True)
                                       for a in e.point_finished.axes})
                elif e.HasField("campaign_finished"):
                    event.update(_campaign(e.campaign_finished))
                elif e.HasField("snapshot"):
                    event.update(_campaign(e.snapshot))
                yield event
                if event["kind"] == "campaign_finished":
                    return
        except grpc.RpcError as e:
            raise RigError(e.code().name, e.details()) from None
        finally:
            stream.cancel()

    def wait(self, campaign_id):
        """Blocks until the campaign ends and returns it (a dict with its final "state")."""
        for event in self.watch(campaign_id):
            if event["kind"] == "campaign_finished":
                return self.get(campaign_id)
        return self.get(campaign_id)

    def results(self, campaign_id):
        """The campaign's "points" list, as `conelab sweep --json` and `conelab campaign results
        --json` print it."""
        r = self._call(self._stub.GetCampaignResults,
                       rig_service_pb2.GetCampaignResultsRequest(campaign_id=campaign_id))
        return [_point(p) for p in r.points]

    def trace(self, campaign_id, point_index, replicate=0, stream="platform", decimation=1,
              as_numpy=False):
        """One recorded stream of a run ("platform" or "tilt"), every `decimation`-th sample:
        {"columns": [...], "rows": [[...], ...]}, the column names with their units ("t_s",
        "act_roll_deg", ...). as_numpy=True: a numpy structured array instead, one float64 field
        per column (trace["act_roll_deg"]), the same values bit for bit (needs numpy)."""
        t = self._call(self._stub.GetPointTrace, rig_service_pb2.GetPointTraceRequest(
            campaign_id=campaign_id, point_index=point_index, replicate=replicate,
            stream=stream, decimation=decimation))
        if as_numpy:
            return traces.records(list(t.columns), t.values)
        n = len(t.columns)
        values = list(t.values)
        return {"columns": list(t.columns),
                "rows": [values[i:i + n] for i in range(0, len(values), n)]}


class LabClient(_Connected):
    """A connection to a lab server (conelab-labd), as RigClient is to a rig server: the same
    token and TLS arguments. Submit's deadline is 180 s (the lab plans the campaign for every
    candidate rig)."""

    def __init__(self, target="127.0.0.1:50061", timeout_s=None, token=None, ca_file=None,
                 cert_file=None, key_file=None):
        self.target = target
        self.timeout_s = 30.0 if timeout_s is None else timeout_s
        self.submit_timeout_s = 180.0 if timeout_s is None else timeout_s
        self._channel, self._metadata = _connect(target, token, ca_file, cert_file, key_file, False)
        self._stub = lab_service_pb2_grpc.LabServiceStub(self._channel)

    def _call(self, method, request, timeout=None):
        try:
            return method(request, timeout=timeout or self.timeout_s, metadata=self._metadata)
        except grpc.RpcError as e:
            raise RigError(e.code().name, e.details()) from None

    @staticmethod
    def _campaign(c):
        return {
            "campaign_id": c.campaign_id, "state": _state(c.state), "name": c.name,
            "priority": c.priority, "submitter": c.submitter, "rigs": list(c.capable_rigs),
            "rig_id": c.rig_id, "rig_campaign_id": c.rig_campaign_id, "points": c.points,
            "points_done": c.points_done, "queue_position": c.queue_position,
            "motion_s": c.motion_s, "created_unix_s": c.created_unix_s,
            "started_unix_s": c.started_unix_s, "finished_unix_s": c.finished_unix_s,
            "message": c.error, "history": list(c.history), "shards": list(c.shards),
            "waiting": c.waiting, "eta_s": c.eta_s,
            "attempts": [{"attempt": a.attempt, "rig_id": a.rig_id,
                          "rig_campaign_id": a.rig_campaign_id, "points": list(a.points)}
                         for a in c.attempts],
        }

    def health_checks(self, rig_id):
        """A rig's health checks and control chart: {"rig_id", "checks": [...], "limits": [...]}."""
        r = self._call(self._stub.ListHealthChecks, lab_service_pb2.ListHealthChecksRequest(rig_id=rig_id))
        return json_format.MessageToDict(r, preserving_proto_field_name=True,
                                         including_default_value_fields=True)

    def check_rig(self, rig_id):
        """Queues a health check of the rig now (operator): the rig as a dict."""
        r = self._call(self._stub.CheckRig, lab_service_pb2.CheckRigRequest(rig_id=rig_id))
        return json_format.MessageToDict(r, preserving_proto_field_name=True)

    def rigs(self):
        """Every rig of the lab: a list of dicts (rig_id, endpoint, kind, health, state, ...)."""
        r = self._call(self._stub.ListRigs, lab_service_pb2.ListRigsRequest())
        return [json_format.MessageToDict(x, preserving_proto_field_name=True) for x in r.rigs]

    def submit(self, preset=None, spec=None, replicates=0, freqs=None, device="", seed=0,
               pacing=None, priority=None, tags=(), request_id=None, shard=False,
               device_serial="", on_rig_loss="requeue"):
        """Admits and queues a campaign: {"campaign_id", "created", "rigs", "queue_position"}.
        A campaign no rig can run raises RigError("INVALID_ARGUMENT", ...) naming the point.
        shard: spread its points (or, with fewer points than rigs, their replicates) over the
        capable rigs (the numbers of one rig). device_serial: only rigs with that inclinometer
        mounted. on_rig_loss: "requeue" (its unfinished points go to another rig) or
        "interrupt" (it ends interrupted with its finished points)."""
        if on_rig_loss not in ("requeue", "interrupt"):
            raise ValueError("on_rig_loss must be 'requeue' or 'interrupt'")
        if (preset is None) == (spec is None):
            raise ValueError("give exactly one of preset= and spec=")
        request = lab_service_pb2.SubmitLabCampaignRequest(
            replicates=replicates, device=device, seed=seed, tags=list(tags), shard=shard,
            device_serial=device_serial,
            on_rig_loss=lab_service_pb2.RIG_LOSS_POLICY_INTERRUPT if on_rig_loss == "interrupt"
            else lab_service_pb2.RIG_LOSS_POLICY_REQUEUE,
            request_id=request_id if request_id is not None else uuid.uuid4().hex)
        if priority is not None:
            request.priority = priority
        _fill_submission(request, preset, spec, freqs, pacing)
        r = self._call(self._stub.SubmitLabCampaign, request, timeout=self.submit_timeout_s)
        return {"campaign_id": r.campaign_id, "created": r.created, "rigs": list(r.rigs),
                "queue_position": r.queue_position,
                "parts": [{"rigs": list(p.rigs), "points": list(p.points)} for p in r.parts],
                "warning": r.warning}

    def get(self, campaign_id):
        return self._campaign(self._call(
            self._stub.GetLabCampaign, lab_service_pb2.GetLabCampaignRequest(campaign_id=campaign_id)))

    def list(self):
        r = self._call(self._stub.ListLabCampaigns, lab_service_pb2.ListLabCampaignsRequest())
        return [self._campaign(c) for c in r.campaigns]

    def cancel(self, campaign_id):
        return self._campaign(self._call(
            self._stub.CancelLabCampaign,
            lab_service_pb2.CancelLabCampaignRequest(campaign_id=campaign_id)))

    def wait(self, campaign_id, poll_s=0.2):
        """Polls until the campaign ends and returns it."""
        import time
        while True:
            c = self.get(campaign_id)
            if c["state"] not in ("queued", "running", "unspecified"):
                return c
            time.sleep(poll_s)

    def results(self, campaign_id):
        """The points pulled so far, each with its "rig_id", in `campaign results`' shape."""
        r = self._call(self._stub.GetLabCampaignResults,
                       lab_service_pb2.GetLabCampaignResultsRequest(campaign_id=campaign_id))
        return [_point(p) for p in r.points]
