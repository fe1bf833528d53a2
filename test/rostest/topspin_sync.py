"""Synchronisation for the rostest nodes (docs/design/testing.md): wait on events and counts,
never on time alone. A timeout here is only a failure bound: it ends the wait with an
AssertionError naming what did not happen.

The graph is asked the ROS way: the master for who publishes / subscribes a topic and where a
node lives, each node's own slave API (getBusInfo: its connections, getBusStats: messages per
connection) for whether a connection is up and how many messages went through it. Within a
nodelet manager the connections are INTRAPROCESS and are listed the same way."""
import itertools
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from rosgraph_msgs.msg import Clock, Log
from sensor_msgs.msg import TimeReference
from std_msgs.msg import Empty
from topspin.msg import BallObservation, BallSpin

_CALLER = "/topspin_sync"


def wait_until(condition, timeout, what, poll=0.02):
    """condition()'s first truthy value; AssertionError naming `what` after `timeout` [s]
    (wall time, whatever the ROS clock does)."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError("%s: not within %.0f s" % (what, timeout))
        if rospy.core.is_shutdown():
            raise AssertionError("%s: ROS shut down while waiting" % what)
        time.sleep(poll)


def _master():
    return rosgraph.Master(_CALLER)


def node_proxy(node):
    return xmlrpc.client.ServerProxy(_master().lookupNode(node))


def publishers(topic):
    """Names of the nodes registered as publishers of `topic`."""
    pubs, _, _ = _master().getSystemState()
    return next((nodes for t, nodes in pubs if t == topic), [])


def subscribers(topic):
    _, subs, _ = _master().getSystemState()
    return next((nodes for t, nodes in subs if t == topic), [])


def _bus_info(node, proxy=None):
    r = (proxy or node_proxy(node)).getBusInfo(_CALLER)
    return r[2] if len(r) == 3 and isinstance(r[0], int) else r


def _bus_stats(node, proxy=None):
    """(publications, subscriptions): per topic, its connections' rows (see sent_to, received).
    rospy answers [code, msg, [pub, sub, srv]], roscpp [pub, sub]; rospy's publication rows carry
    an extra total before the connection list."""
    r = (proxy or node_proxy(node)).getBusStats(_CALLER)
    stats = r[2] if len(r) == 3 and isinstance(r[0], int) else r
    pub = {e[0]: e[-1] for e in stats[0]}
    sub = {e[0]: e[-1] for e in stats[1]}
    return pub, sub


def outbound(topic, to_node, from_node=None):
    """Connections, at every publisher of `topic` (or at `from_node` only), that deliver to node
    `to_node` (connected), as (publisher node, connection id)."""
    found = []
    for node in publishers(topic) if from_node is None else [from_node]:
        try:
            rows = _bus_info(node)
        except (OSError, rosgraph.MasterException, xmlrpc.client.Error):
            continue  # registered but gone or not answering yet: not connected
        for row in rows:
            conn, dest, direction, _, t, connected = row[:6]
            if t == topic and direction == "o" and dest == to_node and connected:
                found.append((node, conn))
    return found


def links(topic):
    """Connected subscriber links of `topic`, over all its publishers (within a nodelet
    manager each subscribing nodelet is a link of its own)."""
    n = 0
    for node in publishers(topic):
        try:
            rows = _bus_info(node)
        except (OSError, rosgraph.MasterException, xmlrpc.client.Error):
            continue
        n += sum(1 for r in rows if r[4] == topic and r[2] == "o" and r[5])
    return n


def _nodelet_list_service():
    """The nodelet manager's `list` service type (nodelet/NodeletList: no request, `string[]
    nodelets`), made here because Debian ships no python module for nodelet's services."""
    import genpy.dynamic
    req = genpy.dynamic.generate_dynamic("nodelet/NodeletListRequest", "")
    res = genpy.dynamic.generate_dynamic("nodelet/NodeletListResponse", "string[] nodelets")
    return type("NodeletList", (), {
        "_type": "nodelet/NodeletList",
        "_md5sum": "99c7b10e794f5600b8030e697e946ca7",  # /usr/include/nodelet/NodeletList.h
        "_request_class": req["nodelet/NodeletListRequest"],
        "_response_class": res["nodelet/NodeletListResponse"]})


_NodeletList = None


def loaded_nodelets(manager):
    """The nodelets (resolved names) the nodelet manager `manager` has loaded, from its `list`
    service: a name is listed once the manager's load service ran the nodelet's onInit. Empty
    while the manager or its service is not up."""
    global _NodeletList
    if _NodeletList is None:
        _NodeletList = _nodelet_list_service()
    try:
        return set(rospy.ServiceProxy(manager.rstrip("/") + "/list", _NodeletList)().nodelets)
    except (rospy.ServiceException, rospy.ROSException, OSError):
        return set()


def wait_for_nodelets(loaders, manager, timeout=60.0):
    """Blocks until every nodelet in `loaders` (the names of their `nodelet load` nodes) runs in
    the nodelet manager `manager` (resolved name), as its `list` service says (the loaders run
    without a bond: scripts/loader_guard). Inside the manager a nodelet's subscriptions connect
    to the manager's publishers at once (intraprocess), so a loaded nodelet is a connected one."""
    missing = lambda: [n for n in loaders if n not in loaded_nodelets(manager)]
    return wait_until(lambda: not missing(), timeout,
                      "nodelets %s loaded in %s" % (loaders, manager), poll=0.1)


def wait_for_connection(topic, to_node, timeout=30.0, publisher_count=1, from_node=None):
    """Blocks until `publisher_count` publishers of `topic` (or `from_node`) are connected to
    node `to_node`."""
    return wait_until(lambda: len(outbound(topic, to_node, from_node)) >= publisher_count,
                      timeout, "%s%s connected to %s" % (
                          topic, "" if from_node is None else " of " + from_node, to_node),
                      poll=0.05)


def wait_for_subscribers(publisher, count=1, timeout=30.0):
    """Blocks until the rospy publisher has `count` connected subscribers."""
    return wait_until(lambda: publisher.get_num_connections() >= count, timeout,
                      "%d subscriber(s) of %s" % (count, publisher.resolved_name), poll=0.05)


def sent_to(topic, to_node, from_node=None):
    """Messages the publishers of `topic` (or `from_node`) have sent (queued on the connection)
    to `to_node`."""
    total = 0
    for node, conn in outbound(topic, to_node, from_node):
        pub, _ = _bus_stats(node)
        total += _messages_sent(pub.get(topic, []), {conn})
    return total


def _messages_sent(rows, conns):
    """Messages a publication's stats rows count on the connections `conns`. roscpp's rows:
    [id, bytes, message bytes, messages, 0]; rospy's: [id, bytes, messages, connected]."""
    return sum(row[3] if len(row) >= 5 else row[2] for row in rows if row[0] in conns)


def received(node, topic, from_node=None):
    """Messages node `node` has received on its subscription to `topic` (before its callback
    queue), over all its publishers (or from `from_node` only); 0 without a subscription.
    roscpp's getBusStats lists only one publisher link per subscription (the row index is never
    advanced), so for a roscpp node with more links than rows this raises instead of
    miscounting: count there only on topics with one publisher."""
    _, sub = _bus_stats(node)
    rows = sub.get(topic, [])
    info = [r for r in _bus_info(node) if r[4] == topic and r[2] == "i"]
    if len(info) > len(rows):
        raise AssertionError("%s lists %d links on %s but stats for %d: cannot count there"
                             % (node, len(info), topic, len(rows)))
    if from_node is not None:
        uri = _master().lookupNode(from_node)
        links = {r[0] for r in info if r[1] == uri}
        rows = [r for r in rows if r[0] in links]
    return sum(row[2] for row in rows)  # subscription rows: [id, bytes, messages, drops, ...]


class CaughtUp:
    """A callable: True when node `node` has received (before its callback queue) every message
    that node `from_node` has sent (queued) to it on each of `topics`, counted as sent_to() and
    received() count (one publisher per topic). The two nodes' slave APIs are looked up once
    (they must not restart meanwhile): four slave-API calls a check, cheap enough for every
    frame of a lockstep run."""

    def __init__(self, node, topics, from_node):
        self.node, self.topics, self.from_node = node, topics, from_node
        self.uri = _master().lookupNode(from_node)
        self.out, self.inn = xmlrpc.client.ServerProxy(self.uri), node_proxy(node)

    def __call__(self):
        out_info, (out_stats, _) = (_bus_info(self.from_node, self.out),
                                    _bus_stats(self.from_node, self.out))
        in_info, (_, in_stats) = _bus_info(self.node, self.inn), _bus_stats(self.node, self.inn)
        for topic in self.topics:
            conns = {r[0] for r in out_info
                     if r[4] == topic and r[2] == "o" and r[1] == self.node and r[5]}
            links = {r[0] for r in in_info if r[4] == topic and r[2] == "i" and r[1] == self.uri}
            got = sum(row[2] for row in in_stats.get(topic, []) if row[0] in links)
            if got != _messages_sent(out_stats.get(topic, []), conns):
                return False
        return True


def dropped(node, topic):
    """Messages node `node` dropped from its subscription queue on `topic` (roscpp counts them;
    0 where a client library does not)."""
    _, sub = _bus_stats(node)
    return sum(max(0, row[3]) for row in sub.get(topic, []) if len(row) > 4)


def wait_received_all(topic, node, timeout=30.0, have=None, from_node=None):
    """Blocks until `node` has received every message the publishers of `topic` have sent it
    so far; returns that count (0 when none was sent: then nothing is waited for). For this
    node, `have` (a function: how many its callbacks collected) is waited for too (rospy
    counts a message just before it runs the callbacks). `from_node`: only what that publisher
    sent."""
    last = {}

    def done():
        last["sent"] = sent_to(topic, node, from_node)
        last["received"] = received(node, topic, from_node)
        return (last["sent"],) if last["received"] == last["sent"] else None
    try:
        n = wait_until(done, timeout, "%s has every message on %s" % (node, topic), poll=0.05)[0]
    except AssertionError as e:
        raise AssertionError("%s (sent %s, received %s; %s: %s)" % (
            e, last.get("sent"), last.get("received"), node, _bus_stats(node)))
    if have is not None:
        wait_until(lambda: have() >= n, timeout, "the callbacks on %s ran %d times" % (topic, n))
    return n


def start_simulator(timeout=30.0, topic="/topspin/sim/start"):
    """Opens BallSimulator's ~wait_for_start gate: a latched std_msgs/Empty on sim/start, kept
    until the simulator has it (its subscription connected). Returns the publisher (keep it)."""
    pub = rospy.Publisher(topic, Empty, queue_size=1, latch=True)
    pub.publish(Empty())
    wait_for_subscribers(pub, 1, timeout)
    return pub



class Drain:
    """Knows when a TrajectoryPrediction nodelet has processed everything sent to it before:
    a sentinel goes into its callback queue behind the rest and it answers with a warning.
    One nodelet's callbacks run in order, so by that warning every earlier message was
    processed and its states and predictions published; drain() then waits until this node has
    every message the nodelet sent it on the output topics.
    kind "observation": an observation in a frame nobody broadcasts (its own name each time,
    so any number of drains); dropped with "no transform from '<frame>'". It goes wherever the
    observations go (a recorder records it: the frame starts with PREFIX).
    kind "spin": a BallSpin without frame_id on <ns>/spin, dropped with "dropping spin" (the
    warning is throttled: one drain per 2 s and nodelet). Neither changes a filter, a state or
    a prediction (only the nodelet's count of invalid input)."""

    PREFIX = "topspin_sync_sentinel_"
    _count = itertools.count(1)

    def __init__(self, topic, manager, outputs=None, kind="observation"):
        """outputs: {topic: function giving how many messages this node's callbacks collected}."""
        self.topic, self.manager, self.kind = topic, manager, kind
        self.outputs = dict(outputs or {})
        self.logs = []
        rospy.Subscriber("/rosout", Log, self.logs.append, queue_size=10000)
        self.pub = rospy.Publisher(topic, BallObservation if kind == "observation" else BallSpin,
                                   queue_size=10)

    def connect(self, timeout=30.0):
        wait_for_connection(self.topic, self.manager, timeout, from_node=rospy.get_name())
        wait_for_connection("/rosout", rospy.get_name(), timeout, from_node=self.manager)
        for t in self.outputs:
            wait_for_connection(t, rospy.get_name(), timeout)

    def drain(self, timeout=30.0):
        """Returns when everything sent to the nodelet before was processed and its outputs
        are here."""
        since = len(self.logs)
        if self.kind == "observation":
            text = "%s%d" % (self.PREFIX, next(Drain._count))
            m = BallObservation()
            m.header.stamp = rospy.Time.now()
            m.header.frame_id = text
            m.position_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
            m.source = "topspin_sync"
        else:
            text = "dropping spin"
            m = BallSpin()
            m.header.stamp = rospy.Time.now()
        self.pub.publish(m)
        wait_until(lambda: any(text in l.msg and l.name == self.manager
                               for l in self.logs[since:]), timeout,
                   "%s processed everything before the sentinel on %s" % (self.manager, self.topic))
        for t, have in self.outputs.items():
            wait_received_all(t, rospy.get_name(), timeout, have)


class FrameClock:
    """Drives /clock (latched: a node that starts late has the time at once) one camera frame
    at a time on an integer-nanosecond grid, and knows the simulator's frames from its time
    references (sim/frame_time, stamped on the frame)."""

    def __init__(self, rate_hz, t0_s=1.0, topic="/topspin/sim/frame_time"):
        self.dt = int(round(1e9 / rate_hz))
        self.now = int(round(t0_s * 1e9))
        self.cond = threading.Condition()
        self.last_frame = -1  # the latest frame's stamp [ns]
        self.frames = 0
        self.sub = rospy.Subscriber(topic, TimeReference, self._on,
                                    queue_size=10000)
        self.pub = rospy.Publisher("/clock", Clock, queue_size=10, latch=True)
        self._publish()

    def _on(self, m):
        with self.cond:
            self.last_frame = max(self.last_frame, m.header.stamp.to_nsec())
            self.frames += 1
            self.cond.notify_all()

    def _publish(self):
        secs, nsecs = divmod(self.now, 10**9)
        self.pub.publish(Clock(clock=rospy.Time(secs, nsecs)))

    def step(self, timeout=60.0):
        """One frame period on; returns once the simulator has published that frame (its
        stamp on the simulator's own grid, within half a period of the clock)."""
        self.now += self.dt
        self._publish()
        with self.cond:
            if not self.cond.wait_for(lambda: self.last_frame > self.now - self.dt // 2, timeout):
                raise AssertionError("the simulator published no frame at clock %.6f s within "
                                     "%.0f s (its last %.6f s)" % (self.now * 1e-9, timeout,
                                                                   self.last_frame * 1e-9))
