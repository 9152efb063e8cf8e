fn main() { eprintln!("tingrow: the command-line tool is being built"); std::process::exit(2); }
