//! One module per subcommand.
pub mod contact;
