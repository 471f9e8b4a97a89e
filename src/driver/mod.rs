//! The drivers that put the sans-IO engine and the simulated rig on real buses: the gateway
//! daemon and the rig's real-time loop, with what they need around them — interfaces and their
//! outages, latency histograms, the record file, the status JSON, the service manager's
//! notifications, and the control channel that stops them (injected, so a test or an embedding
//! program can stop them without signals). Their sockets are injected too ([`link_socket`]):
//! SocketCAN in the product, an in-memory bus ([`fake`]) in host tests.

pub mod bus_health;
pub mod control;
pub mod daemon;
pub mod fake;
pub mod histogram;
pub mod link;
pub mod link_socket;
pub mod metrics;
pub mod notify;
pub mod record;
pub mod rig;
pub mod socket;
pub mod status;
