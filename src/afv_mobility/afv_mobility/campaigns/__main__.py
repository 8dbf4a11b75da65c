"""``python -m afv_mobility.campaigns``: print the campaign file's JSON Schema
(docs/schemas/campaign.schema.json).
"""
import json

from afv_mobility.campaigns.spec import campaign_json_schema


def main() -> None:
    print(json.dumps(campaign_json_schema(), indent=2))


# Only when run: importing the module (a walk of the package's modules does) prints nothing.
if __name__ == '__main__':
    main()
