"""``python -m afv_ride.campaigns``: print the campaign file's JSON Schema
(docs/schemas/campaign.schema.json).
"""
import json

from afv_ride.campaigns.spec import campaign_json_schema

print(json.dumps(campaign_json_schema(), indent=2))
