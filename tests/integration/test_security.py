"""Authentication and authorization of the rig server for real: TLS with client certificates
(generated here with openssl), bearer tokens of every role against every call, per-submitter
queue and watch-stream limits, and the configurations the server refuses to start with."""
import http.client
import json
import os
import ssl
import subprocess
import tempfile
import time
import unittest
import urllib.error
import urllib.request

from harness import BIN, RIGD, SHORT_SPEC, Server, new_token
from conelab_client import RigClient, RigError

LONG_SPEC = dict(SHORT_SPEC, name="long", pacing="PACING_REALTIME",
                 points=[dict(SHORT_SPEC["points"][0], periods=40)])


def openssl(*args, cwd):
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True)


def make_pki(d):
    """A CA, a server certificate for 127.0.0.1/localhost and a client certificate, all signed by
    the CA; and a second, unrelated CA."""
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    for ca in ("ca", "other-ca"):
        openssl("req", "-x509", *ec, "-keyout", f"{ca}.key", "-out", f"{ca}.crt", "-days", "2",
                "-subj", f"/CN=conelab test {ca}", cwd=d)
    for name, ext in (("server", "subjectAltName=IP:127.0.0.1,DNS:localhost"),
                      ("client", "extendedKeyUsage=clientAuth")):
        openssl("req", *ec, "-keyout", f"{name}.key", "-out", f"{name}.csr", "-subj",
                f"/CN=conelab test {name}", cwd=d)
        with open(os.path.join(d, f"{name}.ext"), "w") as f:
            f.write(ext + "\n")
        openssl("x509", "-req", "-in", f"{name}.csr", "-CA", "ca.crt", "-CAkey", "ca.key",
                "-CAcreateserial", "-out", f"{name}.crt", "-days", "2", "-extfile", f"{name}.ext",
                cwd=d)


class SecurityTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        d = cls.d = cls.dir.name
        make_pki(d)
        cls.tokens, entries = {}, []
        for name, role in (("vic", "viewer"), ("op", "operator"), ("op2", "operator"),
                           ("ada", "admin")):
            token, entry = new_token(name, role)
            cls.tokens[name] = token
            entries.append(entry)
            with open(os.path.join(d, f"{name}.token"), "w") as f:
                f.write(token + "\n")
        cls.config = os.path.join(d, "rigd.json")
        with open(cls.config, "w") as f:
            json.dump({"tls": {"cert_file": os.path.join(d, "server.crt"),
                               "key_file": os.path.join(d, "server.key"),
                               "client_ca_file": os.path.join(d, "ca.crt")},
                       "tokens": entries,
                       "limits": {"max_queued_per_submitter": 2, "max_watch_streams": 2}}, f)
        cls.server = Server(os.path.join(d, "rig.db"), args=["--config", cls.config],
                            plaintext=False, client_kwargs=cls.tls(token=cls.tokens["ada"]))
        # A finished campaign of op's, for the read calls.
        cls.done = cls.client("op").submit(spec=SHORT_SPEC)
        cls.client("op").wait(cls.done)

    @classmethod
    def tearDownClass(cls):
        admin = cls.server.client
        for c in admin.list():
            if c["state"] in ("queued", "running"):
                admin.cancel(c["campaign_id"])
        cls.server.stop()
        cls.dir.cleanup()

    @classmethod
    def tls(cls, **kw):
        d = cls.d
        return dict(ca_file=os.path.join(d, "ca.crt"), cert_file=os.path.join(d, "client.crt"),
                    key_file=os.path.join(d, "client.key"), **kw)

    @classmethod
    def client(cls, who):
        token = cls.tokens.get(who, who)  # a name, or a literal token ("" = none)
        return RigClient(cls.server.target, **cls.tls(token=token))

    def code_of(self, call):
        try:
            result = call()
            if hasattr(result, "__next__"):
                next(result)
                result.close()
            return "OK"
        except RigError as e:
            return e.code

    def test_every_role_against_every_call(self):
        done = self.done
        calls = {
            "GetRigInfo": ("viewer", lambda c: c.info()),
            "WhoAmI": ("viewer", lambda c: c.whoami()),
            "ListCampaigns": ("viewer", lambda c: c.list()),
            "GetCampaign": ("viewer", lambda c: c.get(done)),
            "GetCampaignResults": ("viewer", lambda c: c.results(done)),
            "GetPointTrace": ("viewer", lambda c: c.trace(done, 0)),
            "WatchCampaign": ("viewer", lambda c: c.watch(done)),
            # An ended campaign: an authorized caller gets FAILED_PRECONDITION, not a refusal.
            "CancelCampaign": ("operator", lambda c: c.cancel(done)),
            "ResetFaults": ("operator", lambda c: c.reset_faults()),
            "SubmitCampaign": ("operator", lambda c: c.cancel(c.submit(spec=LONG_SPEC))),
        }
        rank = {"viewer": 1, "operator": 2, "admin": 3}
        callers = {"": None, "clb_" + "0" * 64: None, "vic": "viewer", "op": "operator",
                   "ada": "admin"}
        for who, role in callers.items():
            c = self.client(who)
            for name, (needed, call) in calls.items():
                with self.subTest(caller=who or "no token", call=name):
                    code = self.code_of(lambda: call(c))
                    if role is None:
                        self.assertEqual(code, "UNAUTHENTICATED")
                    elif rank[role] < rank[needed]:
                        self.assertEqual(code, "PERMISSION_DENIED")
                    else:
                        self.assertIn(code, ("OK", "FAILED_PRECONDITION"))
                        if name == "CancelCampaign":
                            self.assertEqual(code, "FAILED_PRECONDITION")
            c.close()
        self.assertEqual(self.client("vic").whoami(), {"name": "vic", "role": "viewer"})

    def test_submitter_is_recorded_and_only_admins_cancel_others(self):
        op, op2, ada = self.client("op"), self.client("op2"), self.client("ada")
        cid = op.submit(spec=LONG_SPEC)
        self.assertEqual(op.get(cid)["submitter"], "op")
        with self.assertRaises(RigError) as e:
            op2.cancel(cid)
        self.assertEqual(e.exception.code, "PERMISSION_DENIED")
        self.assertIn("submitted by 'op'", str(e.exception))
        self.assertEqual(ada.cancel(cid)["state"], "cancelled")

    def test_queued_campaigns_per_submitter_are_limited(self):
        op2, ada = self.client("op2"), self.client("ada")
        first, second = op2.submit(spec=LONG_SPEC), op2.submit(spec=LONG_SPEC)
        with self.assertRaises(RigError) as e:
            op2.submit(spec=LONG_SPEC)
        self.assertEqual(e.exception.code, "RESOURCE_EXHAUSTED")
        self.assertIn("limit 2", str(e.exception))
        extra = [ada.submit(spec=LONG_SPEC) for _ in range(3)]  # admins are exempt
        for cid in [first, second, *extra]:
            ada.cancel(cid)
        op2.cancel(op2.submit(spec=LONG_SPEC))  # room again

    def test_watch_streams_are_limited(self):
        ada = self.client("ada")
        cid = ada.submit(spec=LONG_SPEC)
        watchers = [ada.watch(cid) for _ in range(2)]
        for w in watchers:
            self.assertEqual(next(w)["kind"], "snapshot")
        with self.assertRaises(RigError) as e:
            next(ada.watch(cid))
        self.assertEqual(e.exception.code, "RESOURCE_EXHAUSTED")
        for w in watchers:
            w.close()
        time.sleep(0.5)  # the server notices the cancelled streams
        w = ada.watch(cid)
        self.assertEqual(next(w)["kind"], "snapshot")
        w.close()
        ada.cancel(cid)

    def test_transport_requires_tls_with_a_client_certificate(self):
        target = self.server.target
        token = self.tokens["ada"]
        d = self.d
        for kwargs in ({},  # plaintext against TLS
                       {"ca_file": os.path.join(d, "ca.crt")},  # no client certificate
                       {"ca_file": os.path.join(d, "other-ca.crt"),  # a server we do not trust
                        "cert_file": os.path.join(d, "client.crt"),
                        "key_file": os.path.join(d, "client.key")}):
            with self.subTest(**kwargs):
                c = RigClient(target, timeout_s=5, token=token, **kwargs)
                with self.assertRaises(RigError) as e:
                    c.info()
                self.assertEqual(e.exception.code, "UNAVAILABLE")
                c.close()

    def test_cli_takes_token_and_certificates(self):
        d = self.d
        tls = ["--ca", os.path.join(d, "ca.crt"), "--cert", os.path.join(d, "client.crt"),
               "--key", os.path.join(d, "client.key")]
        who = self.server.cli_json("rig", "whoami", extra=[
            "--token-file", os.path.join(d, "op.token"), *tls])
        self.assertEqual(who, {"name": "op", "role": "operator"})
        env = dict(os.environ, CONELAB_TOKEN=self.tokens["vic"])
        out = subprocess.run([BIN, "rig", "whoami", "--server", self.server.target, "--json", *tls],
                             capture_output=True, text=True, env=env)
        self.assertEqual(json.loads(out.stdout)["role"], "viewer")
        denied = self.server.cli("campaign", "submit", "--preset", "paper-classical", check=False,
                                 extra=["--token-file", os.path.join(d, "vic.token"), *tls])
        self.assertEqual(denied.returncode, 1)
        # Named for what it is, not an "internal error", and not put down to the preset's file.
        self.assertTrue(denied.stderr.startswith("conelab: PERMISSION_DENIED: "), denied.stderr)
        self.assertIn("needs the operator role", denied.stderr)
        anonymous = self.server.cli("rig", "info", check=False, extra=tls)
        self.assertEqual(anonymous.returncode, 1)
        self.assertTrue(anonymous.stderr.startswith("conelab: UNAUTHENTICATED: "), anonymous.stderr)
        self.assertIn("no bearer token", anonymous.stderr)

    def test_the_dashboard_serves_https_with_the_servers_tls(self):
        # GIVEN the TLS rig server with its dashboard: HTTPS, client certificates as for gRPC
        d = self.d
        proc = subprocess.Popen([RIGD, "--config", self.config, "--db", os.path.join(d, "web.db"),
                                 "--listen", "127.0.0.1:0", "--http", "127.0.0.1:0", "--rig-id", "rig-https",
                                 "--dds-domain", os.environ.get("CONELAB_DDS_DOMAIN", "62")],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        try:
            proc.stdout.readline()
            line = proc.stdout.readline()
            self.assertTrue(line.startswith("https listening on 127.0.0.1:"), line)
            address = line.split()[-1]

            def get(path, client_cert=True, token="vic"):
                context = ssl.create_default_context(cafile=os.path.join(d, "ca.crt"))
                if client_cert:
                    context.load_cert_chain(os.path.join(d, "client.crt"), os.path.join(d, "client.key"))
                request = urllib.request.Request(f"https://{address}{path}")
                if token:
                    request.add_header("Authorization", "Bearer " + self.tokens[token])
                try:
                    with urllib.request.urlopen(request, context=context, timeout=30) as r:
                        return r.status, r.read().decode()
                except urllib.error.HTTPError as e:
                    return e.code, e.read().decode()

            # THEN a viewer with a client certificate may look, over TLS
            status, body = get("/api/rig")
            self.assertEqual(status, 200, body)
            self.assertEqual(json.loads(body)["rig_id"], "rig-https")
            self.assertEqual(get("/")[0], 200)
            # ... not without a token, nor cancel as a viewer
            self.assertEqual(get("/api/rig", token=None)[0], 401)
            # Without a client certificate the handshake fails; plain HTTP gets no page
            with self.assertRaises((ssl.SSLError, urllib.error.URLError, ConnectionResetError)):
                get("/api/rig", client_cert=False)
            with self.assertRaises((urllib.error.URLError, ConnectionResetError, http.client.HTTPException)):
                urllib.request.urlopen(f"http://{address}/api/rig", timeout=10).read()
        finally:
            proc.terminate()
            proc.wait(timeout=30)
            proc.stdout.close()

    def test_tokens_are_never_logged(self):
        log = self.server.stderr()
        for token in self.tokens.values():
            self.assertNotIn(token, log)
            self.assertNotIn(token[4:20], log)


class RefusedConfigurationTest(unittest.TestCase):
    def start(self, *args):
        with tempfile.TemporaryDirectory() as d:
            return subprocess.run([RIGD, "--db", os.path.join(d, "x.db"), *args],
                                  capture_output=True, text=True, timeout=30)

    def test_refuses_to_start_without_safe_transport_or_tokens(self):
        with tempfile.TemporaryDirectory() as d:
            make_pki(d)
            crt, key = os.path.join(d, "server.crt"), os.path.join(d, "server.key")
            bad_tokens = os.path.join(d, "bad.json")
            with open(bad_tokens, "w") as f:
                json.dump({"tokens": [{"name": "x", "role": "ROLE_ADMIN", "sha256_hex": "abc"}]}, f)
            cases = [
                ([], "no transport security configured"),
                (["--plaintext", "--listen", "0.0.0.0:0"], "loopback listen address only"),
                (["--tls-cert", crt, "--tls-key", key, "--listen", "127.0.0.1:0"],
                 "tls needs bearer tokens"),
                (["--tls-cert", crt, "--listen", "127.0.0.1:0"], "cert_file and key_file"),
                (["--config", bad_tokens, "--plaintext", "--listen", "127.0.0.1:0"],
                 "tokens[0].sha256_hex"),
                (["--plaintext", "--listen", "127.0.0.1:0", "--http", "0.0.0.0:0"],
                 "without TLS the dashboard serves plain HTTP on loopback only"),
            ]
            for args, message in cases:
                with self.subTest(args=args):
                    r = self.start(*args)
                    self.assertEqual(r.returncode, 2, r.stderr)
                    self.assertIn(message, r.stderr)


if __name__ == "__main__":
    unittest.main()
